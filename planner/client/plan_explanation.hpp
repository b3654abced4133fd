#pragma once
// The human text of a plan's symbolic start (when derived from the poses) and of its explanation
// (planner/core/explanation.hpp): the summary sentence, then one line per skeleton family with its
// outcome and cause, and the nearest configuration reached.

#include <iosfwd>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// Writes result["symbolic_init"] when its source is "geometry" and result["explanation"] when present;
/// nothing otherwise. Tolerates missing members (an older daemon).
void print_explanation(std::ostream& out, const nlohmann::json& result);

}  // namespace lsp::planner
