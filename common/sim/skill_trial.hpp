#pragma once
// A skill tried alone in MuJoCo (the model-gap table of `lsp-train eval --physics`): each start,
// given in the skill's own coordinates, is staged in a fresh world of the scene by the skill's
// execution mapping (SkillExecution::stage), the hand settles on it, and the stored policy runs
// closed-loop exactly as in plan execution until the segment settles or the horizon. The state as
// staged is returned, so the caller can roll the skill's own model out from the same start.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/policy/tt_policy.hpp"
#include "common/sim/executor.hpp"
#include "common/sim/scene.hpp"
#include "common/skills/skill.hpp"

namespace lsp::sim {

struct TrialOutcome {
  /// The scene could show the start: the mapping could stage it (a pivot needs a wall), the object
  /// lies over the table and nothing overlaps.
  bool staged = false;
  /// The skill state observed once the hand settled on the staged start (what the policy starts
  /// from; the hand cannot roll, so a pick start loses its roll).
  Eigen::VectorXd start;
  /// The skill's success test on the true final state; how the segment ended ("settled", "horizon",
  /// "fault: ...").
  bool success = false;
  std::string end;
  double sim_s = 0.0;
  /// The true skill state when the segment ended.
  Eigen::VectorXd final;
  /// What happened on the way (for looking at failures): control periods run, those whose hand
  /// command was clipped (to the reach disc, the workspace box, the speed or the rate limit), the
  /// transfers made, and per touching geom pair ("object|table", ...) the periods it touched.
  int periods = 0;
  int clipped_reach = 0, clipped_box = 0, clipped_speed = 0, clipped_rate = 0;
  int transfers = 0;
  std::map<std::string, int> contacts;
  /// Trajectory samples of the object and the hand (20 Hz).
  std::vector<Sample> samples;
};

/// The policy a segment towards `goal` in `world` runs (plan execution gives the stored policy the
/// support guard of that segment, support_guard.hpp).
using SegmentPolicy = std::function<policy::PolicyFunction(const SimWorld& world, const SegmentGoal& goal)>;

/// Runs `skill` with the policy `policy_for` gives each staged segment from every row of `starts`
/// (skill states), horizon_s simulated seconds at most each. Throws std::invalid_argument when the
/// skill's record names no execution mapping or a start has the wrong size.
std::vector<TrialOutcome> trial_skill(const skills::Skill& skill, const SegmentPolicy& policy_for, const SceneSpec& scene,
                                      const tt::PointBatch& starts, double horizon_s);
/// The same with one policy for every segment.
std::vector<TrialOutcome> trial_skill(const skills::Skill& skill, const policy::PolicyFunction& policy, const SceneSpec& scene,
                                      const tt::PointBatch& starts, double horizon_s);

}  // namespace lsp::sim
