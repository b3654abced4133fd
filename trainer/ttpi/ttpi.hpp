#pragma once
// TTPI (Shetty, Xue, Calinon, ICLR 2024): policy iteration with the value function V over the state
// grid and the advantage A(s, a) = r(s, a) + gamma (V(f(s, a)) - V(s)) over the state x action grid,
// both built by TT-cross; the policy is the TT top-k argmax of A (common/policy). Unlike the reference,
// each iteration evaluates its policy to a stated accuracy (multi-step backups until the contraction
// bound on |V - V^pi| is below a fraction of V's range), so V is the skill's discounted return V^pi of
// paper Eq. 14 in reward units, not a truncated one.

#include <cstdint>
#include <functional>
#include <vector>

#include "common/base/config_fields.hpp"
#include "common/policy/rollout.hpp"
#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/cross.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::trainer {

struct TtpiConfig {
  /// Policy iterations (policy evaluation, then advantage, then policy model); [1, 100000].
  int iterations = 30;
  /// Most backups of V per iteration (policy evaluation), each one TT-cross; [1, 1000].
  int value_backups = 1;
  /// Steps k of one backup: V <- sum_{t<k} gamma^t r(x_t, pi(x_t)) + gamma^k V(x_k), rolling the fixed
  /// policy from each grid state the cross asks for. A backup contracts the error by gamma^k, so k
  /// steps in one cross do what k one-step backups do, with one cross's error instead of k; [1, 10000].
  int evaluation_steps = 1;
  /// Policy evaluation stops after the first backup whose error bound gamma^k / (1 - gamma^k) *
  /// max|V_new - V_old| (over the residual points; the contraction bound on |V_new - V^pi|) is at most
  /// this fraction of V's range there; 0 = always value_backups backups; [0, 1).
  double evaluation_tolerance = 0.0;
  /// Held-out random grid states of the residuals and the error bound; [1, 1e6].
  int residual_points = 256;
  /// After the last iteration, evaluate the kept policy (its lookahead frozen on the V it was trained
  /// with, TtpiResult::policy_value) with up to this many backups, to the same tolerance, into
  /// TtpiResult::value (0 = none). Why: a profile may train with few backups per iteration (modified
  /// policy iteration, where more made the ranks diverge), and the planner still needs V^pi of the
  /// policy it executes; [0, 100000].
  int final_evaluation_backups = 0;
  /// Steps k of one backup of the final evaluation (0 = evaluation_steps). Why k > 1 there: a
  /// one-step backup interpolates V after every step, and when a step is short against the node
  /// spacing the fixed point is the value of a process that diffuses between nodes, not of the
  /// rollouts (tiny pull: V -9.0 where the policy collects -5.5); k steps along the policy put the
  /// interpolation only at the bootstrap, weighted by gamma^k. During training the one-step fixed point
  /// is kept: it is what the lookahead policy is consistent with (k-step V made the policy fail);
  /// [0, 10000].
  int final_evaluation_steps = 0;
  /// The steps of one final-evaluation backup: final_evaluation_steps, or evaluation_steps when 0.
  int final_steps() const { return final_evaluation_steps > 0 ? final_evaluation_steps : evaluation_steps; }
  /// TT-cross of V over the state grid (the seed field is ignored: every call derives its own from `seed`).
  tt::CrossOptions value_cross{};
  /// TT-cross of A (and of the reward at the start) over the state x action grid (seed ignored likewise).
  tt::CrossOptions advantage_cross{};
  /// Relative SVD rounding of V after each cross (Frobenius); [0, 1), 0 = none.
  double value_round = 1e-4;
  /// Largest TT rank of V after the rounding (0 = only value_round decides); [0, 100000].
  int value_rank = 0;
  /// Relative SVD rounding of A after each cross (Frobenius); [0, 1), 0 = none.
  double advantage_round = 1e-3;
  /// Start each cross from the pivots of the previous cross of the same tensor (V from V, A from A).
  bool warm_start = true;
  /// Start from V_0(s) = max_a r(s, a) / (1 - gamma), the value of holding the best immediate reward
  /// forever, instead of V_0 = 0 (the reference's start, the default). Why: with one backup per
  /// iteration V_k is the k-step return plus gamma^k V_0, and V_0 = 0 charges nothing for where the
  /// k steps end. For the library's skills the best reward is that of standing still (zero velocity
  /// keeps the state, no action cost), a feasible policy, so V_0 <= V* and value iteration rises
  /// from it to V*. Ignored when gamma = 1; the profiles say where it is used.
  bool rest_start = false;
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
  /// Backups done in this iteration's policy evaluation.
  int backups = 0;
  /// Contraction bound on max|V - V^pi| of the last backup (see evaluation_tolerance), as a fraction
  /// of V's range on the residual points (NaN in iteration 0).
  double value_error_bound = 0.0;
  /// One-step Bellman residual max|V - (r + gamma V o f o pi)| of the evaluated policy on the residual
  /// points, as a fraction of V's range there (NaN in iteration 0).
  double bellman_residual = 0.0;
  /// Cross of A (iteration 0: of the reward).
  tt::CrossStats advantage;
  /// Wall time of this iteration, s.
  double seconds = 0.0;
  /// Success rate of the current policy on the validation starts (NaN when validation is off).
  double validation_success = 0.0;
};

struct TtpiResult {
  /// V over the state grid: the discounted return of the policy (paper Eq. 14), reward units.
  tt::TensorTrain value;
  /// The V the policy's one-step lookahead uses (the one its advantage was built from); equal to
  /// `value` unless a final evaluation ran.
  tt::TensorTrain policy_value;
  /// A over the state x action grid in units of reward_scale, as the cross returned it.
  tt::TensorTrain advantage;
  /// The policy built from `advantage` (model shifted positive, right-orthogonalised); refined (if
  /// config.policy.refine) with policy_lookahead().
  policy::TtPolicy policy;
  /// Normalisation of A (and of the initial reward model): A = (r + gamma (V o f - V)) / reward_scale,
  /// reward_scale = max |r| on the grid, estimated. V is not normalised.
  double reward_scale = 1.0;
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
  /// The final evaluation (backups = 0 when none ran).
  IterationStats final_evaluation;

  /// The lookahead of the final policy: the skill trained and `value` (keep both alive).
  policy::Lookahead lookahead(const skills::Skill& skill) const { return {&skill, &policy_value, {}}; }
  /// The final policy as a function, refined as during training.
  policy::PolicyFunction policy_function(const skills::Skill& skill) const { return policy.function(lookahead(skill)); }
};

/// Called after every iteration (also after iteration 0) with the stats and the result so far (its
/// model is that of the current iteration); returning false stops training after that iteration.
using IterationCallback = std::function<bool(const IterationStats&, const TtpiResult&)>;

/// TtpiConfig's scalar fields and their ranges: what validate checks, to_json writes and the
/// training flags are checked against (the nested crosses, policy and rollout are checked apart).
const std::vector<ConfigField<TtpiConfig>>& ttpi_fields();

/// Throws std::invalid_argument("TtpiConfig.FIELD: VALUE is outside [LO, HI]").
void validate(const TtpiConfig& config);

/// Runs TTPI on the skill. Logs one spdlog info line per iteration and a summary. Deterministic for a
/// given seed: every cross is seeded and its black boxes are pure functions of their index rows.
/// Throws std::invalid_argument on a bad config.
TtpiResult train_ttpi(const skills::Skill& skill, const TtpiConfig& config, const IterationCallback& callback = {});

}  // namespace lsp::trainer
