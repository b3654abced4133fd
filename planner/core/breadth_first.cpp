#include "planner/core/breadth_first.hpp"

#include <stdexcept>
#include <string>

namespace lsp::planner {

BreadthFirstSearch::BreadthFirstSearch(const pddl::Task& task, const pddl::SymbolicState& init, const pddl::Goal& goal,
                                       SkeletonEvaluator evaluator, const MctsConfig& config)
    : task_(task), goal_(goal), evaluator_(std::move(evaluator)), max_length_(config.max_length) {
  check_fields(mcts_fields(), config, "mcts");
  open_.push_back({init, {}});
  seen_.insert(init.words());
}

SearchStatus BreadthFirstSearch::step() {
  while (!open_.empty()) {
    Item it = std::move(open_.front());
    open_.pop_front();
    if (!it.ops.empty() && pddl::satisfies(it.s, goal_)) {
      ++iterations_;
      if (!evaluator_(it.ops, it.s)) return SearchStatus::in_progress;
      ++solved_;
      solutions_.push_back(std::move(it.ops));
      return SearchStatus::solved;
    }
    if (static_cast<int>(it.ops.size()) >= max_length_) continue;
    for (int op : task_.applicable_operators(it.s)) {
      pddl::SymbolicState n = pddl::succ(it.s, task_.operators[op]);
      if (!seen_.insert(n.words()).second) continue;
      std::vector<int> ops = it.ops;
      ops.push_back(op);
      open_.push_back({std::move(n), std::move(ops)});
    }
  }
  return SearchStatus::tree_exhausted;
}

}  // namespace lsp::planner
