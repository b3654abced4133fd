#pragma once
// The simulated scene of a planning domain: geometry.json's scene (table, wall, edge, object, hook,
// reach, workspace) and its physics section, as a sim::SceneSpec.

#include "common/sim/scene.hpp"
#include "planner/core/geometry.hpp"

namespace lsp::planner {

/// Throws std::invalid_argument naming the domain's geometry file and the bad physics field.
sim::SceneSpec scene_spec(const DomainGeometry& geometry);

}  // namespace lsp::planner
