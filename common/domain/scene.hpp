#pragma once
// Scene: the `scene` section of a domain's geometry.json — table, wall, table edge, robot reach,
// object and hook sizes — with its one set of defaults and its one parser, read alike by the planner
// (the geometry of its operators), execution (the MuJoCo scene) and the client's drawings.

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace lsp::domain {

/// The scene constants (SI units). Every key of geometry.json's scene is optional; these are the
/// defaults.
struct Scene {
  /// Table surface extent in x and y, m, and its height z, m.
  double table_x_lo = 0.0, table_x_hi = 1.0, table_y_lo = -0.5, table_y_hi = 0.5, table_z = 0.0;
  /// Wall plane y = wall_y, m; objects live at y < wall_y. Only when has_wall.
  double wall_y = 0.0;
  bool has_wall = false;
  /// Table edge x = edge_x, m (the side grasp needs an overhang past it). Only when has_edge.
  double edge_x = 0.0;
  bool has_edge = false;
  /// Required overhang past the edge for a side grasp, m, >= 0; and the overhang the edge rule aims for.
  double min_overhang = 0.02;
  double edge_overhang = 0.03;
  /// Gap kept from the wall by pull_center (clear_wall), m, >= 0.
  double wall_clearance = 0.05;
  /// Robot base position (x, y), m, and reach radius of the gripper in the plane, m (> 0); has_reach:
  /// the file states a reach (the default is no limit).
  double base_x = 0.0, base_y = 0.0, reach = 1e9;
  bool has_reach = false;
  /// Object full size along its body x, y, z, m (> 0).
  Eigen::Vector3d object_size{0.12, 0.12, 0.12};
  /// Pusher radius, m (push contact gap).
  double pusher_radius = 0.005;
  /// Gripper pitch of a side grasp, rad.
  double side_pitch = 1.5707963267948966;
  /// Hook: handle along tool +x from the corner (length, m); bar along tool +y (length, m); bar
  /// thickness, m; height of the grasp above the table, m.
  double hook_handle = 0.4, hook_bar = 0.15, hook_thickness = 0.02, hook_height = 0.02;
  /// Lift of the gripper when releasing the hook, m.
  double release_lift = 0.1;
};

/// Reads geometry.json's `scene` object (numbers or pi expressions). Throws std::invalid_argument
/// "SOURCE: scene.FIELD: what is wrong" for an unknown key, a malformed value, lo >= hi of a table
/// extent, a size or reach <= 0 or a negative overhang or clearance.
Scene parse_scene(const nlohmann::json& scene, const std::string& source);

}  // namespace lsp::domain
