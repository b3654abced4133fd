#pragma once
// Plan verification: roll each skill's policy out in its simulator from the skill state the plan
// gives it (Gamma_k of the planned start and subgoal), optionally with observation noise and a push
// disturbance, and report per-step success and the final error against the target.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/policy/rollout.hpp"
#include "common/policy/skill_model.hpp"
#include "common/skills/skill.hpp"
#include "planner/core/planner.hpp"

namespace lsp::planner {

/// What a rollout needs of one skill: its simulator and its policy (thread-safe, see PolicyFunction).
struct SkillExecutor {
  const skills::Skill* skill = nullptr;
  policy::PolicyFunction policy;
};
using ExecutorMap = std::map<std::string, SkillExecutor>;

/// Executors from rebuilt stored models (the models must outlive the map).
ExecutorMap executors_from(const std::map<std::string, policy::SkillModel>& models);

/// Most simulation steps per segment a verification may ask for: 40 times the default, already
/// seconds of rollouts for a long plan (the daemon's deadline bounds it as well).
inline constexpr int max_verify_steps = 20000;

struct VerifyConfig {
  /// Simulation steps per segment; [1, max_verify_steps].
  int steps = 500;
  /// Standard deviation of Gaussian noise added to every state the policy observes (skill units: m, rad); >= 0.
  double observation_noise = 0.0;
  /// Push disturbance: at this step of every segment (-1: none) the position coordinates of the state
  /// are displaced by `disturbance_m` along each position axis, m.
  int disturbance_step = -1;
  double disturbance_m = 0.0;
  /// Seed of the observation noise.
  std::uint64_t seed = 0;
  /// Executed final error below which the plan counts as verified; <= 0: the domain's success_error.
  double error_threshold = 0.0;
  /// Polled between chunks of simulation steps (every few milliseconds of work): true abandons the
  /// verification (Verification::interrupted). Empty: never. Must be thread-safe if shared.
  std::function<bool()> stop;
};

struct StepCheck {
  std::string action;
  std::string skill;
  /// Every segment of the step ends in the skill's success region.
  bool success = false;
  /// Largest residual of the step's segments at the end of the rollout: distance of the final skill
  /// state from the skill's goal (positions m and angles rad combined in one Euclidean norm).
  double residual = 0.0;
};

struct Verification {
  std::vector<StepCheck> steps;
  /// Planned final error plus the last step's residual: an upper bound (triangle inequality) on the
  /// executed final error when the last skill regulates to the planned final configuration.
  double final_error = 0.0;
  bool verified = false;
  /// VerifyConfig::stop fired: the steps are incomplete and nothing is verified.
  bool interrupted = false;
};

/// Verifies a solution. Throws std::invalid_argument when a skill of the plan has no executor.
Verification verify_solution(const DomainGeometry& geometry, const Solution& solution, const ExecutorMap& executors,
                             const VerifyConfig& config = {});

}  // namespace lsp::planner
