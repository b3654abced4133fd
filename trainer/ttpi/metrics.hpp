#pragma once
// Evaluation of a trained skill (paper Table I): success rate over random starts by rollouts of the
// policy, and value prediction over random state pairs: the fraction where sign(V(x1) - V(x2)) equals
// sign(Rc(x1) - Rc(x2)), Rc the discounted return of the actual rollout (paper Eq. 14).

#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/base/config_fields.hpp"
#include "common/policy/rollout.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::trainer {

/// n states drawn uniformly: continuous axes from the centred `fraction` of [lo, hi], categorical axes
/// uniformly over their values. fraction in (0, 1]. Consumes n * dims draws of rng.
tt::PointBatch sample_states(const tt::Grid& grid, int n, double fraction, std::mt19937_64& rng);

struct EvalConfig {
  /// Random starts for the success rate; [0, 1e7].
  int starts = 1000;
  /// Random state pairs for the value prediction; [0, 1e7].
  int pairs = 1000;
  /// Starts are drawn from the centred fraction of every continuous state axis; (0, 1]. 1: the whole
  /// state domain, as the paper evaluates ("1000 initial states in skill domains").
  double start_fraction = 1.0;
  /// Pair states are drawn from the centred fraction of every continuous state axis; (0, 1]. 1: the
  /// whole state domain ("1000 state pairs in the state domain").
  double pair_fraction = 1.0;
  /// Horizon T (steps) and block size of the rollouts; Rc is truncated at T.
  policy::RolloutConfig rollout{};
  /// Seed of the random starts and pairs.
  std::uint64_t seed = 7;
};

/// Median, 90th percentile and maximum of a sample (all 0 for an empty one).
struct Spread {
  double median = 0.0, p90 = 0.0, max = 0.0;
};
/// The spread of v (nearest-rank percentiles).
Spread spread_of(Eigen::VectorXd v);

struct EvalResult {
  /// Fraction of starts whose final state succeeds.
  double success_rate = 0.0;
  /// Fraction of pairs whose V difference has the sign of the Rc difference (ties count when both are 0).
  double value_prediction = 0.0;
  int starts = 0;
  int pairs = 0;
  /// Mean discounted return over the starts, reward units.
  double mean_return = 0.0;
  /// Spread over the starts of the final state's distance from the goal (Skill::goal_errors): position
  /// in m, orientation in rad. Shows a policy that stops short of its goal inside the success test.
  Spread final_position_error, final_orientation_error;
  /// The starts whose final state failed the success test and those final states (rows match).
  tt::PointBatch failed_starts, failed_finals;
  /// Wall time, s.
  double seconds = 0.0;
};

/// Adds the final-error spreads to j: "final_position_error_m" and "final_orientation_error_deg", each
/// {"median", "p90", "max"}.
void write_final_errors(const EvalResult& e, nlohmann::json& j);

/// "final error median/p90/max: position A/B/C mm, orientation D/E/F deg" for a text report.
std::string final_errors_text(const EvalResult& e);

/// EvalConfig's scalar fields and their ranges (the rollout and the seed apart): what validate checks,
/// the JSON reader and writer use and `lsp-train eval`'s flags are checked against.
const std::vector<ConfigField<EvalConfig>>& eval_fields();

/// Throws std::invalid_argument("EvalConfig.FIELD: VALUE is outside [LO, HI]").
void validate(const EvalConfig& config);

/// The pair states evaluate() uses for config: rows (2p, 2p + 1) are pair p (drawn after the starts,
/// from config.seed).
tt::PointBatch evaluation_pairs(const tt::Grid& grid, const EvalConfig& config);

/// CPU time of this process so far (all threads), s: a training cost a shared machine does not stretch.
double process_cpu_seconds();

/// Value prediction of V (over the skill's state grid, any positive scale) against returns Rc of the
/// same states: pairs (2p, 2p + 1) of rows. values.size() == returns.size(), even.
double value_prediction(const Eigen::VectorXd& values, const Eigen::VectorXd& returns);

/// A batched value function: V at each row of a state batch (N x state dims) -> N values.
using ValueFunction = std::function<Eigen::VectorXd(const tt::PointBatch&)>;

/// The evaluation protocol every method shares (TTPI, SAC, PPO): starts and pairs drawn in one order
/// from config.seed, success and return by rollouts of the policy, value prediction of V on the pairs.
EvalResult evaluate(const skills::Skill& skill, const policy::PolicyFunction& policy, const ValueFunction& value, const EvalConfig& config);

/// Success rate and value prediction of (policy, V) on the skill. V is evaluated at the pair states by
/// interpolation over skill.state_grid().
EvalResult evaluate(const skills::Skill& skill, const policy::PolicyFunction& policy, const tt::TensorTrain& value,
                    const EvalConfig& config);

}  // namespace lsp::trainer
