#include "common/domain/scene.hpp"

#include <map>
#include <stdexcept>

#include "common/base/numbers.hpp"

namespace lsp::domain {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& what) {
  throw std::invalid_argument(source + ": " + field + ": " + what);
}

Eigen::VectorXd numbers(const nlohmann::json& v, int n, const std::string& source, const std::string& field) {
  if (!v.is_array() || static_cast<int>(v.size()) != n)
    fail(source, field, "expected an array of " + std::to_string(n) + " numbers, got " + v.dump());
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out(i) = parse_number_json(v[static_cast<std::size_t>(i)], source + ": " + field + "[" + std::to_string(i) + "]");
  return out;
}

}  // namespace

Scene parse_scene(const nlohmann::json& sc, const std::string& source) {
  Scene s;
  if (!sc.is_object()) fail(source, "scene", "expected an object");
  const std::map<std::string, double*> fields{
      {"min_overhang", &s.min_overhang},   {"edge_overhang", &s.edge_overhang}, {"wall_clearance", &s.wall_clearance},
      {"reach", &s.reach},                 {"pusher_radius", &s.pusher_radius}, {"side_pitch", &s.side_pitch},
      {"hook_handle", &s.hook_handle},     {"hook_bar", &s.hook_bar},           {"hook_thickness", &s.hook_thickness},
      {"hook_height", &s.hook_height},     {"release_lift", &s.release_lift},   {"table_z", &s.table_z},
      {"wall_y", &s.wall_y},               {"edge_x", &s.edge_x}};
  for (const auto& [k, v] : sc.items()) {
    const std::string f = "scene." + k;
    if (k == "comment") continue;
    if (k == "table_x") {
      const Eigen::VectorXd r = numbers(v, 2, source, f);
      s.table_x_lo = r(0), s.table_x_hi = r(1);
    } else if (k == "table_y") {
      const Eigen::VectorXd r = numbers(v, 2, source, f);
      s.table_y_lo = r(0), s.table_y_hi = r(1);
    } else if (k == "robot_base") {
      const Eigen::VectorXd r = numbers(v, 2, source, f);
      s.base_x = r(0), s.base_y = r(1);
    } else if (k == "object_size") {
      s.object_size = numbers(v, 3, source, f);
      if ((s.object_size.array() <= 0).any()) fail(source, f, "sizes must be > 0, got " + v.dump());
    } else if (const auto it = fields.find(k); it != fields.end()) {
      *it->second = parse_number_json(v, source + ": " + f);
    } else {
      fail(source, f, "unknown scene field");
    }
  }
  s.has_wall = sc.contains("wall_y");
  s.has_edge = sc.contains("edge_x");
  s.has_reach = sc.contains("reach");
  if (!(s.table_x_lo < s.table_x_hi) || !(s.table_y_lo < s.table_y_hi)) fail(source, "scene.table_x/table_y", "need lo < hi");
  if (!(s.reach > 0)) fail(source, "scene.reach", "must be > 0, got " + std::to_string(s.reach));
  if (s.min_overhang < 0 || s.wall_clearance < 0) fail(source, "scene.min_overhang/wall_clearance", "must be >= 0");
  return s;
}

}  // namespace lsp::domain
