#pragma once
// A drawing of a plan as a hand-written SVG document: for every solution a top view of the scene
// (table, wall, table edge, reach region) with the object's footprint at the start, at every subgoal
// and at the target, the path between them and the tool, and a side view when the plan flips or lifts.

#include <string>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// The SVG of a `plan` result (planner/core/request.hpp). `geometry` is the domain's geometry.json as
/// the daemon's `domains` method serves it (angles may be "pi/2" strings); `initial` the whole initial
/// configuration {object, end_effector[, tool]}; `target` the request's target parts (null entries and
/// missing parts are drawn from the last subgoal of each solution, or the start without one). One row
/// per solution, one colour per skill, a legend. Elements are tagged for machines:
/// class="footprint" with data-solution / data-step ("start", 1..K, "target"), and the same for
/// class="side-footprint" and class="tool". Throws std::invalid_argument naming the entry of the
/// geometry or result it cannot read.
std::string plan_svg(const nlohmann::json& geometry, const nlohmann::json& initial, const nlohmann::json& target,
                     const nlohmann::json& result, const std::string& title);

}  // namespace lsp::planner
