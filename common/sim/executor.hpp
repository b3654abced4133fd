#pragma once
// Executor: runs skills closed-loop in a SimWorld. The policy sees the observed scene (object and hook
// poses with optional Gaussian noise, the hand's joints) mapped to its skill state by the skill's
// execution mapping, at the control period (100 Hz); the physics steps in between (500 Hz). Between
// skills the hand moves by transfers (open if it must let go, lift above everything, move, lower,
// close if it must grasp). Disturbances (a push force on the object over a time window) and the
// trajectory samples (every sample_period_s) are handled here, so every caller gets them alike. The run
// stops, never throws, when the simulation becomes unsound or the caller's stop callback says so.

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/policy/tt_policy.hpp"
#include "common/sim/skill_execution.hpp"
#include "common/sim/world.hpp"
#include "common/skills/skill.hpp"

namespace lsp::sim {

/// Model mismatch and disturbances of one execution, all seeded.
struct Perturbation {
  /// Multiplies every contact friction; (0, 10].
  double friction_scale = 1.0;
  /// Multiplies the object's (and hook's) mass; (0, 10].
  double mass_scale = 1.0;
  /// Standard deviation of the Gaussian noise on observed positions (m) and angles (rad); [0, 0.1].
  double observation_noise = 0.0;
  /// Push on the object: force (N, world frame, |f| <= 100), from push_start_s for push_duration_s
  /// (execution time, s); push_start_s < 0: none.
  Eigen::Vector3d push_force_n = Eigen::Vector3d::Zero();
  double push_start_s = -1.0;
  double push_duration_s = 0.0;
  std::uint64_t seed = 0;

  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const;
};

/// One trajectory sample.
struct Sample {
  double t = 0.0;
  int step = 0;
  std::string skill;
  skills::Pose6 object = skills::Pose6::Zero();
  skills::Pose6 hand = skills::Pose6::Zero();
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  bool disturbed = false;
};

struct SegmentResult {
  /// The skill's success test held when the segment ended.
  bool success = false;
  /// Residual of the final skill state (the skill record's residual).
  double residual = 0.0;
  double duration_s = 0.0;
  /// "settled", "horizon", "dropped" (carrying, the body left the pads), "fault: ...", "stopped".
  std::string end;
};

class Executor {
 public:
  /// Applies the perturbation's scales to the world. Throws std::invalid_argument for a bad perturbation.
  Executor(SimWorld& world, const Perturbation& perturbation);

  SimWorld& world() { return world_; }
  /// Observation with noise.
  Observation observe();
  /// Observation without noise (what is reported, not what the policy sees).
  Observation truth() const;

  /// Runs the skill from the current state until its success test holds, its residual stopped
  /// improving and its observed state stopped moving (settled), or horizon_s. `policy` is the skill's
  /// (one row per call).
  SegmentResult run_segment(const skills::Skill& skill, const policy::PolicyFunction& policy, const SkillExecution& mapping,
                            const SegmentGoal& goal, double horizon_s);
  /// Transfer to `target`: opening >= 0 sets the fingers during the move (releasing first when they
  /// hold something), < 0 keeps them (carrying); grasp closes them at the end. False on a fault/stop.
  /// With `retarget` (carrying): called once the hand is above the target, the target it gives
  /// replaces `target` before lowering (a held body that drooped in the pads on the way moves the
  /// hand pose that puts it where it must go).
  bool transfer(const HandPose& target, double opening, bool grasp, const std::function<HandPose()>& retarget = {});
  /// Moves through `via` and on to `target` without lifting (the fingers as they are), turning at the
  /// full rate limit. With clearance > 0 (m) the path is valid for the object where it is now: once
  /// the observed object has moved further than that (beyond what observation noise explains), the
  /// hand stops where it is and the call returns. False on a fault/stop.
  bool move_through(const std::vector<HandPose>& via, const HandPose& target, double clearance = 0.0);
  /// Sets the gripper and waits `wait_s` with the hand still.
  bool grip(double opening, double wait_s);

  /// Labels for the samples.
  void set_label(int step, const std::string& skill) {
    step_ = step;
    skill_ = skill;
  }
  /// Polled every control period; true stops the run ("stopped").
  void set_stop(std::function<bool()> stop) { stop_ = std::move(stop); }
  /// Trajectory samples so far, every sample_period_s of simulated time.
  const std::vector<Sample>& samples() const { return samples_; }
  double sample_period_s = 0.05;
  /// Transfers made so far (a push's face switches, a pull's regrasps, ...).
  int transfers() const { return transfers_; }
  /// "" or why the run ended early ("fault: ...", "stopped").
  const std::string& failure() const { return failure_; }

 private:
  // One control period with this command (clipped by the world); false when the run must end.
  bool advance(const HandPose& target, const Eigen::Matrix<double, 5, 1>& velocity);
  // With `floor`: polled every period, the lowest the hand may go (the path and its end rise to it).
  // With `halt`: polled every period; true ends the move where the hand is (a success).
  bool move_straight(const HandPose& to, double speed, double turn_rate = -1.0, const std::function<double()>& floor = {},
                     const std::function<bool()>& halt = {});

  SimWorld& world_;
  Perturbation pert_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::function<bool()> stop_;
  std::vector<Sample> samples_;
  double next_sample_ = 0.0;
  int substeps_ = 5;
  int step_ = 0;
  int transfers_ = 0;
  std::string skill_;
  std::string failure_;
  HandPose target_;
};

}  // namespace lsp::sim
