#pragma once
// The human text of `plan` and `verify` results: each solution as a numbered skeleton with a table of
// its subgoals (start, one row per step, target) in aligned columns with units in the headers.

#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// `v` with `digits` fixed decimals, without a "-0.000": values that round to zero print as zero.
std::string fixed_text(double v, int digits);

/// A text table whose columns are padded to their widest cell, two spaces apart; cells of the columns
/// flagged in `right` are right-aligned (numbers), the others left-aligned. Lines start with `indent`.
void print_aligned(std::ostream& out, const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                   const std::vector<bool>& right, const std::string& indent = "");

/// Writes a `plan` result (planner/core/request.hpp): a summary line (solutions, time, status), then
/// for every solution "solution k: a -> b -> c", its objective, final error, violation and verified,
/// and a table: the start, one row per step (action, skill, the object pose of its subgoal, the tool
/// pose when the domain has one, V_k) and the target (unscored entries "_"). Positions are printed in
/// m, angles in degrees. `geometry` is the domain's geometry.json (null: skills shown as "?"),
/// `request` the plan request sent (for the initial configuration and the target). Throws
/// std::invalid_argument naming the entry of the result that is missing or of the wrong type.
void print_plan(std::ostream& out, const nlohmann::json& request, const nlohmann::json& result, const nlohmann::json& geometry);

/// Writes one plan.progress report ({"event", "elapsed_ms", "solution"}) as one line: time, "new
/// solution" or "improved", the skeleton, objective and final error. Fields it lacks are shown "?".
void print_progress(std::ostream& out, const nlohmann::json& report);

/// Writes a `verify` result: verified or not, executed and planned final error, and per step the
/// action, skill, success and residual. `label` names what was verified ("npm solution 1").
void print_verification(std::ostream& out, const std::string& label, const nlohmann::json& result);

}  // namespace lsp::planner
