#pragma once
// A search over skeletons (ground operator sequences) behind one interface: each step proposes at most
// a few skeletons to an evaluator that optimises their subgoals, so the planner polls its deadline
// between steps. The searches (MCTS for LSP, breadth first for the STAP-style baseline) are in their
// own files; search_registry.hpp names them for requests, the CLI and the benchmarks.

#include <chrono>
#include <functional>
#include <optional>
#include <vector>

#include "planner/pddl/task.hpp"

namespace lsp::planner {

using Clock = std::chrono::steady_clock;

/// When to stop a search: any of deadline, iteration budget, or enough solutions.
struct Termination {
  /// Wall-clock deadline; none = no time limit.
  std::optional<Clock::time_point> deadline;
  /// Maximum iterations H̃ (paper: 100); >= 1.
  int max_iterations = 100;
  /// Stop once this many solved iterations happened Ñs (paper: 5; they may repeat a skeleton); >= 1.
  int solutions = 5;
  /// Extra stop request (e.g. the client went away), polled between steps; empty = never.
  std::function<bool()> stop;

  /// The deadline passed or a stop was requested.
  bool timed_out() const { return (deadline && Clock::now() >= *deadline) || (stop && stop()); }
};

/// Outcome of a step or of a whole search (expected outcomes are statuses, not exceptions).
enum class SearchStatus { in_progress, solved, timeout, iterations_exhausted, tree_exhausted };
const char* to_string(SearchStatus s);

/// Decides whether a skeleton (ground operator indices, in order) reaches the target; `final` is the
/// symbolic state after it. Called at most once per distinct skeleton if the caller caches.
using SkeletonEvaluator = std::function<bool(const std::vector<int>& ops, const pddl::SymbolicState& final)>;

class SkeletonSearch {
 public:
  virtual ~SkeletonSearch() = default;
  /// One step; solved when it found a skeleton that reaches the target, tree_exhausted when nothing
  /// is left to propose, else in_progress.
  virtual SearchStatus step() = 0;
  /// Steps counted against Termination::max_iterations, and those that solved.
  virtual int iterations() const = 0;
  virtual int solved_iterations() const = 0;
  /// Every skeleton of a solved step, in the order found (a search may find one twice).
  virtual const std::vector<std::vector<int>>& solutions() const = 0;
};

/// Steps until the termination says stop (enough solved steps, the deadline or a stop request, the
/// iteration budget) or nothing is left; returns the reason (tree_exhausted after a solved step
/// counts as solved).
SearchStatus run_search(SkeletonSearch& search, const Termination& termination);

}  // namespace lsp::planner
