#pragma once
// The LSP loop (paper Alg. 2): MCTS proposes skeletons from the symbolic state, the subgoal optimiser
// decides whether each reaches the geometric target (cached per skeleton), until enough solutions, the
// iteration budget or the deadline.
//
// The STAP-style baseline (paper Sec. V-C, Table III, Fig. 4), precisely:
//  1. skeletons come from a breadth-first search from symbolic_init over applicable ground operators
//     (in operator index order, a state seen before is not queued again, at most mcts.max_length
//     operators), and a skeleton counts when its final state satisfies symbolic_goal (goal states are
//     not extended) — so the shortest goal-reaching skeletons come first, deterministically;
//  2. each is handed, in that order, to the same optimiser with the feasibility objective
//     J = -sum_k ||x̄_kT - x̄_k0|| - lambda ||x̄_KT - x̄_T|| - violations (ObjectiveConfig::PathCost::
//     euclidean): among the subgoals that satisfy the switch constraints and reach the target it picks
//     the ones closest to where each step starts in Euclidean configuration space, which is the paper's
//     "feasible configuration closest to the initialisation";
//  3. the first skeleton whose result reaches the target is returned (query.solutions > 1 continues to
//     the next ones); its reported values V_k are the true skill values at those subgoals, so the
//     cumulative reward can be compared with LSP's.
// Before optimising, both loops skip skeletons whose structural error bound is above the threshold
// (PlannerConfig::screen).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/core/geometry.hpp"
#include "planner/core/mcts.hpp"
#include "planner/core/objective.hpp"
#include "planner/core/symbolic_start.hpp"
#include "planner/pddl/task.hpp"

namespace lsp::planner {

/// A domain: its grounded PDDL task, its geometry and which start atoms follow from the poses.
struct PlanningDomain {
  std::string name;
  pddl::Task task;
  DomainGeometry geometry;
  StartRules start;
};

/// Loads `<dir>/domain.pddl`, `problem.pddl`, `geometry.json` and, if present, `start.json`, and
/// checks that every lifted action has a geometric spec. Throws (std::invalid_argument / ParseError / std::runtime_error) naming the file.
PlanningDomain load_planning_domain(const std::filesystem::path& dir);

/// The skills a domain's operators run, sorted.
std::vector<std::string> required_skills(const DomainGeometry& geometry);
/// Loads `<dir>/<skill>.h5` (with its "value" tensor) for every skill in `skills`. Throws
/// store::StoreError naming the file and the problem.
SkillLibrary load_skill_library(const std::filesystem::path& dir, const std::vector<std::string>& skills);

/// A validated planning query (see request.hpp for its JSON form).
struct PlanQuery {
  Eigen::VectorXd initial;
  Target target;
  pddl::SymbolicState symbolic_init;
  std::optional<pddl::Goal> symbolic_goal;
  /// The skeleton search, a name of search_names() (search_registry.hpp): "lsp" (MCTS; no symbolic
  /// goal needed, with one a skeleton must also satisfy it) or "stap" (needs one).
  std::string search = "lsp";
  /// Ñs: stop after this many solved iterations (LSP) / feasible skeletons (STAP); [1, 100].
  int solutions = 5;
  /// H̃: MCTS iterations (LSP) or skeletons tried (STAP); [1, 1e6].
  int max_iterations = 100;
  std::uint64_t seed = 0;
  /// Wall-clock budget, ms; none = unlimited.
  std::optional<double> deadline_ms;
  /// cem-md, shooting or ttgo.
  std::string optimizer = "cem-md";
  /// lambda of Eq. 15; >= 0.
  double lambda = 100.0;
  /// CEM-MD only: resume each solution's paused run to convergence before returning it (paper Alg. 1).
  /// false returns the subgoals found when the run paused (PlannerConfig::first_solution_error: final
  /// error below 0.01 within the violation tolerance), for callers that need a plan fast rather than
  /// the converged optimum (measured with lsp-plan-bench daemon: see docs/RESULTS.md).
  bool converge = true;
};

struct Solution;

/// What a progress callback is told about: a skeleton reached the target for the first time (its
/// first subgoals), or a solution's objective improved while its optimisation went on.
enum class ProgressEvent { solution, improved };
/// Called on the planning thread, in order, with the solution as it is now and the ms since the plan
/// began. Only solutions that reach the target are reported.
using ProgressCallback = std::function<void(ProgressEvent event, const Solution& solution, double elapsed_ms)>;

struct PlannerConfig {
  MctsConfig mcts;
  /// Final error under which the target counts as reached; <= 0 means the domain's success_error.
  double error_threshold = 0.0;
  /// Largest total switch-constraint / out-of-model violation of a solution, m or rad; >= 0.
  double violation_tolerance = 1e-3;
  /// CEM-MD only: a skeleton's run pauses as soon as its best subgoals reach the target with a final
  /// error below this (m / rad; capped at the reach threshold) within the violation tolerance, so the
  /// search learns "solved" without waiting for convergence; after the search each solution's run is
  /// resumed to convergence (CemRun, with CemConfig's smaller convergence population; with
  /// converge_population 0 the same samples as an uninterrupted run, the paper's Alg. 1). Departure from the paper: Alg. 2 gives the MCTS its reward
  /// after a converged optimisation; here the reward comes at the pause (measured on the benchmark:
  /// 6–9 generations instead of 20–40 to converge), which only changes when the search learns it.
  /// 0.01 is half the tightest CEM-MD error of paper Table II (0.02, NPM), so even a plan cut short
  /// by the deadline (no resume) meets it. <= 0: run each skeleton to convergence first.
  double first_solution_error = 0.01;
  /// Skip skeletons whose structural final-error bound (SkeletonObjective::error_lower_bound) is
  /// already above the threshold: they cannot reach the target, whatever the optimiser does.
  bool screen = true;
  /// Optimiser overrides (JSON object, see make_optimizer).
  nlohmann::json optimizer_options = nlohmann::json::object();
  /// OpenMP threads of this plan's batched evaluations (TT evaluation included), set on the calling
  /// thread for the call and restored after; 0 leaves the caller's setting. Default 1: a server runs
  /// requests in parallel on its own workers, and on a busy 2-core machine a second spinning OpenMP
  /// thread per request was measured to slow a plan from 0.15 s to 6 s; >= 0.
  int threads = 1;
  /// Polled between search steps and before each optimiser run: true stops the search as a timeout
  /// (the daemon passes its request's cancellation); empty = never. Must be thread-safe if shared.
  std::function<bool()> stop;
  /// Anytime results: told of each new solution and each improvement of one (see ProgressEvent);
  /// empty = nobody listens, and nothing is computed for it.
  ProgressCallback on_progress;
};

struct Solution {
  /// Ground operator names and their lifted actions.
  std::vector<std::string> skeleton;
  std::vector<std::string> actions;
  /// Decision vector and its evaluation (subgoals, V_k, objective, final error, violation).
  Eigen::VectorXd z;
  Evaluation evaluation;
  /// Set by verification (rollouts of the skill policies); empty when not verified.
  std::optional<bool> verified;
};

struct PlanStats {
  /// MCTS iterations (LSP) or skeletons tried (STAP).
  int iterations = 0;
  /// Optimiser runs (distinct skeletons optimised).
  int optimizer_calls = 0;
  /// Distinct skeletons rejected by the structural error bound without optimising.
  int screened = 0;
  /// Time in the optimiser, ms; for TTGO split into TT-cross (approximation) and the rest (inference).
  double optimizer_ms = 0.0;
  double approximation_ms = 0.0;
  double inference_ms = 0.0;
  double elapsed_ms = 0.0;
  /// Time until the first solution, ms; negative when none was found.
  double first_solution_ms = -1.0;
  /// CPU time of the planning thread until the first solution, ms (its OpenMP helpers not counted;
  /// on a loaded machine this, not the wall time, compares variants); negative when none was found.
  double first_solution_cpu_ms = -1.0;
  /// Outcome: solved, timeout, iterations_exhausted, tree_exhausted, no_skeleton.
  std::string status;
};

/// A skeleton the search handed to the optimiser or screened out, and what came of it (the material
/// of explanations: explanation.hpp).
struct SkeletonReport {
  std::vector<std::string> skeleton;
  std::vector<std::string> actions;
  /// Rejected by the structural bound (`bound`), never optimised.
  bool screened = false;
  StructuralBound bound;
  /// Optimised: the evaluation of its best subgoals, and whether they reach the target.
  Evaluation evaluation;
  bool reached = false;
};

struct PlanResult {
  /// Distinct solved skeletons, best objective first.
  std::vector<Solution> solutions;
  PlanStats stats;
  /// Every skeleton screened or optimised, in the order the search first reached it.
  std::vector<SkeletonReport> tried;
};

/// Plans for the query. Deterministic for a given seed when no deadline binds.
/// Throws std::invalid_argument for a skill missing from the library or a bad optimiser option.
PlanResult plan(const PlanningDomain& domain, const SkillLibrary& library, const PlanQuery& query, const PlannerConfig& config = {});

}  // namespace lsp::planner
