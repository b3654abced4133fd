#pragma once
// Batched closed-loop rollouts of a policy in a skill simulator: per start, whether the final state
// succeeds and the discounted return Rc = sum_{t<T} gamma^t r(x_t, pi(x_t)) (paper Eq. 14, truncated
// at the horizon T; the tail is at most gamma^T max|r| / (1 - gamma)).

#include <Eigen/Core>

#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"

namespace lsp::policy {

struct RolloutConfig {
  /// Horizon T: steps simulated per start; [1, 1e7].
  int steps = 500;
  /// Starts simulated together (one batched policy / step / reward call per block and step); [1, 1e6].
  /// Blocks run in parallel (OpenMP), so the policy must be thread-safe.
  int block = 128;
};

struct RolloutResult {
  /// success(p): the state after the last step passes the skill's success test.
  skills::BoolArray success;
  /// reached(p): the success test passed at some step t in [0, T].
  skills::BoolArray reached;
  /// Rc(p) = sum_{t<T} gamma^t r(x_t, u_t), in the skill's reward units.
  Eigen::VectorXd discounted_return;
  /// States after the last step (N x state dims).
  tt::PointBatch final_state;
  /// Fraction of starts with success(p).
  double success_rate() const;
};

/// Rolls `policy` out from every row of `starts` (N x state dims) for config.steps steps.
/// Deterministic (the simulator and a TT policy are). Throws std::invalid_argument on a bad config or a
/// start batch whose width is not the skill's state dimension.
RolloutResult rollout(const skills::Skill& skill, const PolicyFunction& policy, const tt::PointBatch& starts,
                      const RolloutConfig& config = {});

}  // namespace lsp::policy
