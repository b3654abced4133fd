#pragma once
// Why a plan found no solution (or, on request, why it found these): per skeleton family the search
// optimised or screened out, the cause with its numbers — the skill state outside (or at the edge of)
// its trained box, the switch constraint violated, the coordinates no subgoal can move — the best final
// error, the nearest configuration reached without violations, the target coordinates beyond the
// robot's reach, and one sentence saying it.
//
// JSON: {summary, status, families: [{skeleton, outcome: reached|missed|screened, reason, final_error,
//   violation, bounds: [{kind, what, value, lo, hi, by}]}], target_bounds: [...], best_final_error,
//   nearest: {object, end_effector[, tool]} | null, nearest_skeleton, error_threshold}.
// A bound's `by` is how far `value` lies outside [lo, hi] (0: on the edge, binding); its kind is
// skill_box, switch_constraint, fixed_coordinate, reach (a target position beyond the robot's reach) or
// nearest (without solutions: the target coordinates the nearest configuration reached misses, the
// largest first, as many as must be closed to get below the threshold; lo = hi = the value reached).

#include <nlohmann/json.hpp>

#include "planner/core/planner.hpp"

namespace lsp::planner {

/// error_threshold: final error under which the target counts as reached; violation_tolerance: the
/// largest violation a solution may have (PlannerConfig).
nlohmann::json explain_plan(const PlanningDomain& domain, const SkillLibrary& library, const PlanQuery& query, const PlanResult& result,
                            double error_threshold, double violation_tolerance);

}  // namespace lsp::planner
