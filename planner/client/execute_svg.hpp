#pragma once
// A drawing of an executed plan (the daemon's `execute` result) as a hand-written SVG document: a top
// view and a side view of the scene (table, wall), the object's footprint along the executed
// trajectory (every 0.5 s) and the hand's path, one colour per skill, the hook in PM, the samples
// where the push disturbance acted marked in red, the start solid and the target dashed. Elements are
// tagged for machines: class="footprint" / "side-footprint" with data-skill, class="hand-path",
// class="disturbance", class="target".

#include <string>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// Throws std::invalid_argument (via nlohmann::json's errors) when the result lacks scene or samples.
std::string execute_svg(const nlohmann::json& result, const std::string& title);

}  // namespace lsp::planner
