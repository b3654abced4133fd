#include "planner/execution/scene_from_geometry.hpp"

namespace lsp::planner {

sim::SceneSpec scene_spec(const DomainGeometry& g) {
  sim::SceneSpec s;
  const Scene& sc = g.scene;
  s.name = g.domain;
  s.table_x_lo = sc.table_x_lo, s.table_x_hi = sc.table_x_hi;
  s.table_y_lo = sc.table_y_lo, s.table_y_hi = sc.table_y_hi;
  s.table_z = sc.table_z;
  // A table edge is the end of the table top (table_x_hi): what overhangs it is unsupported.
  if (sc.has_edge) s.table_x_hi = std::min(s.table_x_hi, sc.edge_x);
  s.has_wall = sc.has_wall;
  s.wall_y = sc.wall_y;
  s.object_size = sc.object_size;
  s.pusher_radius = sc.pusher_radius;
  s.has_tool = g.has_tool;
  s.hook_handle = sc.hook_handle, s.hook_bar = sc.hook_bar, s.hook_thickness = sc.hook_thickness, s.hook_height = sc.hook_height;
  for (int i = 0; i < 3; ++i) {
    s.hand_lo(i) = g.workspace_lo(kEx + i);
    s.hand_hi(i) = g.workspace_hi(kEx + i);
  }
  s.physics = sim::parse_physics(g.physics, "models/domains/" + g.domain + "/geometry.json");
  s.base_x = sc.base_x, s.base_y = sc.base_y, s.reach = sc.reach + s.physics.reach_margin_m;
  return s;
}

}  // namespace lsp::planner
