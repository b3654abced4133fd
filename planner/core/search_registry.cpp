#include "planner/core/search_registry.hpp"

#include <stdexcept>

#include "common/base/text.hpp"
#include "planner/core/breadth_first.hpp"

namespace lsp::planner {
namespace {

const std::vector<SearchEntry>& search_entries() {
  static const std::vector<SearchEntry> entries = {
      {"lsp", false, ObjectiveConfig::PathCost::value,
       [](const SearchSetup& s) -> std::unique_ptr<SkeletonSearch> { return std::make_unique<Mcts>(s.task, s.init, s.evaluator, s.mcts, s.seed); }},
      {"stap", true, ObjectiveConfig::PathCost::euclidean, [](const SearchSetup& s) -> std::unique_ptr<SkeletonSearch> {
         if (!s.goal) throw std::invalid_argument("symbolic_goal: the STAP baseline needs a symbolic goal");
         return std::make_unique<BreadthFirstSearch>(s.task, s.init, *s.goal, s.evaluator, s.mcts);
       }}};
  return entries;
}

}  // namespace

const SearchEntry* find_search(const std::string& name) {
  for (const SearchEntry& e : search_entries())
    if (e.name == name) return &e;
  return nullptr;
}

const SearchEntry& search_entry(const std::string& name) {
  if (const SearchEntry* e = find_search(name)) return *e;
  throw std::invalid_argument(unknown_message("mode", name, search_names()));
}

const std::vector<std::string>& search_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const SearchEntry& e : search_entries()) n.push_back(e.name);
    return n;
  }();
  return names;
}

}  // namespace lsp::planner
