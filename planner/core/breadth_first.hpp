#pragma once
// The STAP-style baseline's skeleton source (paper Sec. V-C): breadth first over symbolic states from
// the start (duplicate states pruned), operators in index order, so that skeletons reaching the
// symbolic goal come out shortest first, deterministically. Goal states are not extended.

#include <cstdint>
#include <deque>
#include <set>
#include <vector>

#include "planner/core/mcts.hpp"
#include "planner/core/search.hpp"

namespace lsp::planner {

class BreadthFirstSearch final : public SkeletonSearch {
 public:
  /// task, goal and evaluator must outlive the search.
  /// Skeletons up to config.max_length (checked with mcts_fields()).
  BreadthFirstSearch(const pddl::Task& task, const pddl::SymbolicState& init, const pddl::Goal& goal, SkeletonEvaluator evaluator,
                     const MctsConfig& config);
  /// Expands states until one goal skeleton is evaluated (an iteration) or none is left.
  SearchStatus step() override;
  int iterations() const override { return iterations_; }
  int solved_iterations() const override { return solved_; }
  const std::vector<std::vector<int>>& solutions() const override { return solutions_; }

 private:
  struct Item {
    pddl::SymbolicState s;
    std::vector<int> ops;
  };
  const pddl::Task& task_;
  const pddl::Goal& goal_;
  SkeletonEvaluator evaluator_;
  int max_length_;
  std::deque<Item> open_;
  std::set<std::vector<std::uint64_t>> seen_;
  int iterations_ = 0, solved_ = 0;
  std::vector<std::vector<int>> solutions_;
};

}  // namespace lsp::planner
