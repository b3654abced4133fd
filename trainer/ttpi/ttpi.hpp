#pragma once
// TTPI (Shetty, Xue, Calinon, ICLR 2024): generalised policy iteration with the value function V over
// the state grid and the advantage A(s, a) = r(s, a) + gamma (V(f(s, a)) - V(s)) / dt over the
// state x action grid, both built by TT-cross; the policy is the TT top-k argmax of A (common/policy).

#include <cstdint>
#include <functional>
#include <vector>

#include "common/policy/rollout.hpp"
#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/cross.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::trainer {

struct TtpiConfig {
  /// Policy iterations (policy evaluation, then advantage, then policy model); [1, 100000].
  int iterations = 30;
  /// Bellman backups V <- dt r(s, pi(s)) + gamma V(f(s, pi(s))) per iteration, each one TT-cross; [1, 1000].
  int value_backups = 1;
  /// TT-cross of V over the state grid (the seed field is ignored: every call derives its own from `seed`).
  tt::CrossOptions value_cross{};
  /// TT-cross of A (and of the reward at the start) over the state x action grid (seed ignored likewise).
  tt::CrossOptions advantage_cross{};
  /// Relative SVD rounding of V after each cross (Frobenius); [0, 1), 0 = none.
  double value_round = 1e-4;
  /// Relative SVD rounding of A after each cross (Frobenius); [0, 1), 0 = none.
  double advantage_round = 1e-3;
  /// Start each cross from the pivots of the previous cross of the same tensor (V from V, A from A).
  bool warm_start = true;
  /// Top-k beam width and shift margin of the policy.
  policy::TtPolicyConfig policy{};
  /// Starts of the per-iteration validation rollouts (0 = no validation); [0, 1e6].
  int validation_starts = 64;
  /// Validation starts are drawn uniformly from the centred fraction of every continuous state axis
  /// (categorical axes: any value); (0, 1].
  double validation_fraction = 1.0;
  /// Horizon and block of the validation rollouts.
  policy::RolloutConfig validation_rollout{};
  /// Return the model of the iteration with the best validation success (ties: the later one) instead
  /// of the last one. Why: with an approximate V (TT-cross at a bounded rank) policy iteration is not
  /// monotone and can degrade once the ranks saturate; the validation set detects it. Ignored when
  /// validation is off.
  bool keep_best = true;
  /// Stop once the validation success has stayed below the best seen for this many iterations in a
  /// row (0 = run all iterations). Why: when V's ranks reach rmax the capped cross's error grows by
  /// orders of magnitude and the policy collapses for good (push, see profiles.cpp); the iterations
  /// after that only cost time. Needs validation; [0, 100000].
  int stop_patience = 0;
  /// Seed of every random choice (cross pivots and held-out points, validation starts).
  std::uint64_t seed = 1;
};

/// Progress after one iteration (iteration 0: the initial, reward-greedy policy).
struct IterationStats {
  int iteration = 0;
  /// Cross of V in this iteration (the last backup; evaluations summed over all backups).
  tt::CrossStats value;
  /// Cross of A (iteration 0: of the reward).
  tt::CrossStats advantage;
  /// Wall time of this iteration, s.
  double seconds = 0.0;
  /// Success rate of the current policy on the validation starts (NaN when validation is off).
  double validation_success = 0.0;
};

struct TtpiResult {
  /// V over the state grid, in units of dt * normalised reward (Rc ~= value_scale * V).
  tt::TensorTrain value;
  /// A over the state x action grid (normalised reward units), as the cross returned it.
  tt::TensorTrain advantage;
  /// The policy built from `advantage` (model shifted positive, right-orthogonalised); refined (if
  /// config.policy.refine) with policy_lookahead().
  policy::TtPolicy policy;
  /// Reward normalisation: r_normalised = r / reward_scale (reward_scale = max |r| on the grid, estimated).
  double reward_scale = 1.0;
  /// reward_scale / dt: converts V to the discounted return in reward units.
  double value_scale = 1.0;
  /// Completed policy iterations.
  int iterations = 0;
  /// The iteration whose model this is (= iterations unless keep_best chose an earlier one).
  int model_iteration = 0;
  /// True when the callback asked to stop before config.iterations.
  bool stopped = false;
  /// True when TtpiConfig::stop_patience ended the training before config.iterations.
  bool patience_stop = false;
  /// Total wall time, s.
  double seconds = 0.0;
  /// One entry per iteration, iteration 0 (initial policy) first.
  std::vector<IterationStats> history;

  /// The lookahead of the final policy: the skill trained and `value` (keep both alive).
  policy::Lookahead lookahead(const skills::Skill& skill) const { return {&skill, &value, value_scale}; }
  /// The final policy as a function, refined as during training.
  policy::PolicyFunction policy_function(const skills::Skill& skill) const { return policy.function(lookahead(skill)); }
};

/// Called after every iteration (also after iteration 0) with the stats and the result so far (its
/// model is that of the current iteration); returning false stops training after that iteration.
using IterationCallback = std::function<bool(const IterationStats&, const TtpiResult&)>;

/// Throws std::invalid_argument naming the field, the bad value and the allowed range.
void validate(const TtpiConfig& config);

/// Runs TTPI on the skill. Logs one spdlog info line per iteration and a summary. Deterministic for a
/// given seed: every cross is seeded and its black boxes are pure functions of their index rows.
/// Throws std::invalid_argument on a bad config.
TtpiResult train_ttpi(const skills::Skill& skill, const TtpiConfig& config, const IterationCallback& callback = {});

}  // namespace lsp::trainer
