#include "planner/core/search.hpp"

#include <stdexcept>

namespace lsp::planner {

const char* to_string(SearchStatus s) {
  switch (s) {
    case SearchStatus::in_progress: return "in_progress";
    case SearchStatus::solved: return "solved";
    case SearchStatus::timeout: return "timeout";
    case SearchStatus::iterations_exhausted: return "iterations_exhausted";
    case SearchStatus::tree_exhausted: return "tree_exhausted";
  }
  return "unknown";
}

SearchStatus run_search(SkeletonSearch& search, const Termination& t) {
  if (t.max_iterations < 1 || t.solutions < 1) throw std::invalid_argument("termination: max_iterations and solutions must be >= 1");
  while (true) {
    if (search.solved_iterations() >= t.solutions) return SearchStatus::solved;
    if (t.timed_out()) return SearchStatus::timeout;
    if (search.iterations() >= t.max_iterations) return SearchStatus::iterations_exhausted;
    if (search.step() == SearchStatus::tree_exhausted)
      return search.solved_iterations() > 0 ? SearchStatus::solved : SearchStatus::tree_exhausted;
  }
}

}  // namespace lsp::planner
