#pragma once
// The skeleton searches by the name requests give as "mode": lsp (MCTS, paper Alg. 2; no symbolic
// goal needed) and stap (breadth first, needs one). An entry says what the planner must know about
// its search; nothing else branches on the names.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/core/mcts.hpp"
#include "planner/core/objective.hpp"

namespace lsp::planner {

/// What a search is built from; all of it outlives the search.
struct SearchSetup {
  const pddl::Task& task;
  const pddl::SymbolicState& init;
  /// The symbolic goal, or nullptr when the request has none.
  const pddl::Goal* goal = nullptr;
  SkeletonEvaluator evaluator;
  MctsConfig mcts;
  std::uint64_t seed = 0;
};

struct SearchEntry {
  std::string name;
  /// The search cannot run without a symbolic goal (such a request is refused).
  bool needs_symbolic_goal = false;
  /// The objective's path cost with this search (the STAP-style baseline scores subgoal distances).
  ObjectiveConfig::PathCost path_cost = ObjectiveConfig::PathCost::value;
  std::function<std::unique_ptr<SkeletonSearch>(const SearchSetup&)> make;
};

/// The entry of `name`, or nullptr when no search has that name.
const SearchEntry* find_search(const std::string& name);
/// The entry of `name`; throws std::invalid_argument naming the allowed names.
const SearchEntry& search_entry(const std::string& name);
/// Every registered search, in registration order.
const std::vector<std::string>& search_names();

}  // namespace lsp::planner
