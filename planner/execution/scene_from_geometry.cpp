#include "planner/execution/scene_from_geometry.hpp"

#include "common/sim/domain_scene.hpp"

namespace lsp::planner {

sim::SceneSpec scene_spec(const DomainGeometry& g) {
  return sim::domain_scene(g.scene, g.domain, g.has_tool, g.workspace_lo.segment<3>(kEx), g.workspace_hi.segment<3>(kEx), g.physics,
                           "models/domains/" + g.domain + "/geometry.json");
}

}  // namespace lsp::planner
