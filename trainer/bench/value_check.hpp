#pragma once
// One skill's stored V against a reference value at random states (what `lsp-bench values` prints per
// row): exact lattice value iteration where the lattice fits, else Monte-Carlo returns of the stored
// policy. See values_bench.cpp for the columns.

#include <cstdint>
#include <string>

#include "common/policy/rollout.hpp"
#include "common/policy/skill_model.hpp"

namespace lsp::trainer::bench {

struct ValueCheckConfig {
  /// Random states compared (lattice states for the DP, uniform over the box for Monte Carlo); >= 2.
  int states = 2000;
  /// Steps of a Monte-Carlo return; >= 1.
  int mc_steps = 800;
  /// Largest lattice for exact value iteration; larger ones use Monte Carlo.
  std::int64_t max_lattice = 20000000;
  /// Lattice nodes of an axis no action moves.
  int fixed_nodes = 101;
  std::uint64_t seed = 1;
  /// Rollouts of the success columns.
  policy::RolloutConfig success_rollout{};
};

struct ValueCheck {
  /// "lattice DP (N states, S sweeps)" or "Monte Carlo (T steps): why no lattice".
  std::string reference;
  int states = 0;
  double corr = 0.0;
  /// mean and max |V - reference| / (max - min of the reference).
  double mean_abs_err_frac = 0.0;
  double max_abs_err_frac = 0.0;
  /// Least-squares slope of the reference on V.
  double slope = 0.0;
  /// Fraction of consecutive state pairs whose V difference has the sign of the reference's.
  double vp_vs_reference = 0.0;
  /// Success of the stored policy from the states after success_rollout.steps.
  double success_policy = 0.0;
  /// Success of the DP-greedy policy on the lattice from the same states (NaN for Monte Carlo).
  double success_reference = 0.0;
  /// Skills with a categorical state axis (push's contact face): at random states, the axis set to
  /// each of its values in turn; the fraction of value pairs whose V difference has the sign of the
  /// Monte-Carlo returns' (category_order), and of states where V's best value is the returns' best
  /// (category_best). NaN without a categorical state axis.
  double category_order = 0.0;
  double category_best = 0.0;
};

/// Throws std::invalid_argument on a bad config.
ValueCheck check_values(const policy::SkillModel& model, const ValueCheckConfig& config);

}  // namespace lsp::trainer::bench
