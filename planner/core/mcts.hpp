#pragma once
// Mcts: Monte Carlo tree search over skill skeletons (paper Sec. IV-B1). The tree is a vector of nodes
// with indices; children are the ground operators whose preconditions hold; UCB1 (Eq. 9) selects; a
// rollout's reward is 1 when the skeleton evaluator (the subgoal optimiser) says the geometric target is
// reached, else 0. Search is a step loop with a termination object (Fast Downward / OMPL style).

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "common/base/config_fields.hpp"
#include "planner/core/search.hpp"
#include "planner/pddl/task.hpp"

namespace lsp::planner {

struct MctsConfig {
  /// Exploration constant C_E of UCB1 (paper: 3); >= 0.
  double exploration = 3.0;
  /// Maximum skeleton length (both skeleton searches); >= 1.
  int max_length = 6;
};
/// MctsConfig's fields and ranges, checked by both skeleton searches (prefix "mcts").
const std::vector<ConfigField<MctsConfig>>& mcts_fields();

class Mcts final : public SkeletonSearch {
 public:
  struct Node {
    pddl::SymbolicState state;
    int parent = -1;
    /// Ground operator that led here (-1 at the root).
    int op = -1;
    int depth = 0;
    std::vector<int> children;
    /// Applicable operators not yet expanded (in random order).
    std::vector<int> untried;
    int visits = 0;
    double reward = 0.0;
    /// The skeleton up to here reaches the target (a terminal: it is not extended further).
    bool solved = false;
    /// No applicable operator or maximum length, and not solved.
    bool dead_end = false;
    /// Nothing left to explore below (a dead end, or all children exhausted and none solved).
    bool exhausted = false;
  };

  /// The root is `init`; evaluator must outlive the search.
  Mcts(const pddl::Task& task, pddl::SymbolicState init, SkeletonEvaluator evaluator, MctsConfig config, std::uint64_t seed);

  /// One iteration: select by UCB1, expand one child, simulate (random applicable operators, each
  /// prefix evaluated) until the target is reached, a dead end, or the maximum length; backpropagate.
  /// Returns solved when this iteration reached the target, tree_exhausted when nothing is left to
  /// explore, else in_progress.
  SearchStatus step() override;
  /// Steps until the termination says stop; returns the reason.
  SearchStatus run(const Termination& termination) { return run_search(*this, termination); }

  const std::vector<Node>& nodes() const { return nodes_; }
  int iterations() const override { return iterations_; }
  int solved_iterations() const override { return solved_iterations_; }
  /// Every skeleton (ground operators) of a solved iteration, in the order found (repeats included).
  const std::vector<std::vector<int>>& solutions() const override { return solutions_; }
  /// The operators from the root to node n.
  std::vector<int> skeleton(int n) const;

 private:
  int add_node(pddl::SymbolicState s, int parent, int op);
  double ucb(int child, int parent) const;
  bool evaluate(const std::vector<int>& ops, const pddl::SymbolicState& s);

  const pddl::Task* task_;
  SkeletonEvaluator evaluator_;
  MctsConfig config_;
  std::mt19937_64 rng_;
  std::vector<Node> nodes_;
  int iterations_ = 0;
  int solved_iterations_ = 0;
  std::vector<std::vector<int>> solutions_;
};

}  // namespace lsp::planner
