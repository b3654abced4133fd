#include "common/sim/domain_scene.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "common/base/numbers.hpp"
#include "common/sim/physics.hpp"

namespace lsp::sim {

SceneSpec domain_scene(const domain::Scene& sc, const std::string& name, bool has_tool, const Eigen::Vector3d& hand_lo,
                       const Eigen::Vector3d& hand_hi, const nlohmann::json& physics, const std::string& source) {
  SceneSpec s;
  s.name = name;
  s.table_x_lo = sc.table_x_lo, s.table_x_hi = sc.table_x_hi;
  s.table_y_lo = sc.table_y_lo, s.table_y_hi = sc.table_y_hi;
  s.table_z = sc.table_z;
  // A table edge is the end of the table top (table_x_hi): what overhangs it is unsupported.
  if (sc.has_edge) s.table_x_hi = std::min(s.table_x_hi, sc.edge_x);
  s.has_wall = sc.has_wall;
  s.wall_y = sc.wall_y;
  s.object_size = sc.object_size;
  s.pusher_radius = sc.pusher_radius;
  s.has_tool = has_tool;
  s.hook_handle = sc.hook_handle, s.hook_bar = sc.hook_bar, s.hook_thickness = sc.hook_thickness, s.hook_height = sc.hook_height;
  s.hand_lo = hand_lo;
  s.hand_hi = hand_hi;
  s.physics = parse_physics(physics, source);
  s.base_x = sc.base_x, s.base_y = sc.base_y, s.reach = sc.reach + s.physics.reach_margin_m;
  return s;
}

SceneSpec domain_scene_file(const std::filesystem::path& file) {
  const std::string src = file.string();
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(src + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument(src + ": not a JSON object");
  const domain::Scene sc = domain::parse_scene(j.value("scene", nlohmann::json::object()), src);
  const bool has_tool = j.value("has_tool", false);
  const nlohmann::json ws = j.contains("workspace") && j["workspace"].contains("end_effector") ? j["workspace"]["end_effector"] : nlohmann::json();
  Eigen::Vector3d lo(0.0, -0.6, 0.0), hi(1.0, 0.6, 0.8);
  for (const char* side : {"lo", "hi"}) {
    if (ws.is_null()) break;
    if (!ws.contains(side) || !ws[side].is_array() || ws[side].size() < 3)
      throw std::invalid_argument(src + ": workspace.end_effector." + side + ": expected an array of at least 3 numbers");
    for (int i = 0; i < 3; ++i)
      (side[0] == 'l' ? lo : hi)(i) = parse_number_json(ws[side][i], src + ": workspace.end_effector." + side + "[" + std::to_string(i) + "]");
  }
  const std::string name = j.value("domain", file.parent_path().filename().string());
  return domain_scene(sc, name, has_tool, lo, hi, j.value("physics", nlohmann::json()), src);
}

}  // namespace lsp::sim
