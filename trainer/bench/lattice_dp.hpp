#pragma once
// Exact value iteration of a skill on a lattice its dynamics map onto itself: the reference V* that
// `lsp-bench values` compares the stored TT value with. Applies to skills whose dynamics act per axis
// (next x_k depends on x_k and the action only) and whose reward is a state part plus an action part
// (pull, pick and place, pivot); both are verified on random lattice states, and so is that every
// step lands on a lattice node, so a skill that breaks them is refused instead of approximated.
//
// Lattice of a continuous axis [lo, hi] moved by the actions: step h = the smallest non-zero move of
// one action (every other move must be an integer multiple of it), nodes {lo + j h} and {hi - j h}
// (clipping at a bound lands on the bound, and a periodic wrap on a node when the period is a multiple
// of h; a non-multiple bound span gives the union of the two combs, which is still closed). An axis no
// action moves (the pivot goal) keeps `fixed_nodes` uniform nodes. Categorical axes are not supported.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"

namespace lsp::trainer::bench {

/// The skill has no lattice DP: a categorical axis, moves that are no multiples of one step, a step
/// off the lattice, dynamics that couple axes, a reward that is not additive, or a lattice larger
/// than max_states.
class LatticeUnavailable : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct LatticeDpConfig {
  /// Nodes of an axis that no action moves; [2, 100000].
  int fixed_nodes = 101;
  /// Largest lattice (states) to build; [1, 1e9].
  std::int64_t max_states = 20000000;
  /// Stop when a sweep changes no value by more than this fraction of max |V|; (0, 1).
  double tolerance = 1e-10;
  /// Give up (throw) after this many sweeps; >= 1.
  int max_sweeps = 100000;
  /// Random lattice states on which the per-axis dynamics and the additive reward are verified; >= 1.
  int checks = 2000;
  std::uint64_t seed = 1;
};

class LatticeDp {
 public:
  /// Builds the lattice and the per-axis transition tables and runs value iteration (Gauss-Seidel,
  /// from V = 0) to the tolerance. Throws std::invalid_argument naming the skill, the axis and what
  /// fails (a categorical axis, moves that are no multiples of one step, a step off the lattice,
  /// dynamics that couple axes, a reward that is not additive).
  LatticeDp(const skills::Skill& skill, const LatticeDpConfig& config = {});

  /// Lattice nodes of each state axis (ascending).
  const std::vector<std::vector<double>>& nodes() const { return nodes_; }
  /// Number of lattice states.
  std::int64_t states() const { return static_cast<std::int64_t>(value_.size()); }
  /// Sweeps value iteration needed.
  int sweeps() const { return sweeps_; }
  /// Lattice state `s` (flat index, last axis fastest) as a point.
  Eigen::VectorXd state(std::int64_t s) const;
  /// V*(s), reward units (discounted return of the optimal policy on the action grid).
  double value(std::int64_t s) const { return value_[static_cast<std::size_t>(s)]; }
  /// Optimal action (row of the action grid's nodes) at state s, ties to the first.
  Eigen::VectorXd action(std::int64_t s) const;
  /// The lattice state after the optimal action (exact: the dynamics map the lattice onto itself).
  std::int64_t next(std::int64_t s) const;

 private:
  double best(std::int64_t s, int* arg) const;

  const skills::Skill* skill_;
  std::vector<std::vector<double>> nodes_;
  std::vector<std::int64_t> stride_;
  // move_[k][i * actions + a]: index on axis k after action a from node i.
  std::vector<std::vector<int>> move_;
  std::vector<double> state_reward_;  // r(s, a_0) per state
  std::vector<double> action_reward_;  // r(s, a) - r(s, a_0), the same for every s
  tt::PointBatch actions_;
  std::vector<double> value_;
  int sweeps_ = 0;
};

}  // namespace lsp::trainer::bench
