#pragma once
// SceneSpec and its MuJoCo model (MJCF text): a table (with a wall along y = wall_y and a table edge
// where the domain has them), the object as a free box, the L-shaped hook as a free body (PM), and a
// floating end effector standing in for the arm, which is not modelled: slide joints x, y, z and hinge
// joints yaw (about world z) and pitch (about the hand's y axis), each driven by a position servo and a
// velocity servo (a Cartesian impedance), with gravity compensated; its origin is the grasp point
// between two parallel finger pads on slide joints. The closed pads are the pusher finger (together
// 2 x pusher_radius wide); open, they grip by contact friction (force-limited servos, nothing welded).
// Every contact is an explicit pair with the friction of PhysicsSpec, so the table of frictions is the
// whole contact model.

#include <string>

#include <Eigen/Core>

#include "common/sim/physics.hpp"

namespace lsp::sim {

struct SceneSpec {
  std::string name = "scene";
  /// Table top extent (m) and height (m).
  double table_x_lo = 0.2, table_x_hi = 0.8, table_y_lo = -0.35, table_y_hi = 0.35, table_z = 0.0;
  /// Wall plane y = wall_y (objects at y < wall_y), m.
  bool has_wall = false;
  double wall_y = 0.35;
  /// Object full size along its body x, y, z, m.
  Eigen::Vector3d object_size{0.12, 0.12, 0.08};
  /// Pusher radius of the skill model, m: each closed pad is pusher_radius thick.
  double pusher_radius = 0.005;
  /// L-shaped hook (PM): handle along tool +x from the corner, bar along tool +y; bar thickness and
  /// height, m.
  bool has_tool = false;
  double hook_handle = 0.4, hook_bar = 0.15, hook_thickness = 0.02, hook_height = 0.02;
  /// Hand workspace box (x, y, z), m: the slide joints' ranges.
  Eigen::Vector3d hand_lo{0.0, -0.6, 0.0}, hand_hi{1.0, 0.6, 0.8};
  /// Robot base (x, y), m, and the hand's reach radius in the plane, m (commands are clipped to it).
  double base_x = 0.0, base_y = 0.0, reach = 1e9;
  PhysicsSpec physics;
};

/// Names of the bodies, joints and geoms the model defines (what SimWorld looks up).
namespace names {
inline constexpr const char* kObject = "object";
/// The object's support feet are geoms kObjectFoot0, kObjectFoot1, ... (see object_feet).
inline constexpr const char* kObjectFoot = "object_foot";
inline constexpr const char* kHook = "hook";
inline constexpr const char* kHandJoints[5] = {"hand_x", "hand_y", "hand_z", "hand_yaw", "hand_pitch"};
inline constexpr const char* kFingers[2] = {"finger_left", "finger_right"};
}  // namespace names

/// The MJCF document of the scene. Throws std::invalid_argument naming a non-positive size or an
/// empty table.
std::string mjcf(const SceneSpec& spec);

/// How many support feet the object has: on each face a grid of small spheres standing
/// object_foot_proud() m out of it, in the object-table and object-floor contacts, so that the table
/// carries the object spread over the face it rests on as the push model's uniform pressure (limit
/// surface) assumes, not at its four corners. The grid's mean distance from the face centre is the
/// uniform pressure's limit-surface constant (skills::limit_surface_c).
int object_feet(const SceneSpec& spec);
double object_foot_proud();

/// Pad half sizes (along the hand x, y, z axes), m: y is half of pusher_radius, so that the two closed
/// pads form a pusher pusher_radius thick on each side of the grasp point.
Eigen::Vector3d pad_half_size(const SceneSpec& spec);

/// Stiffness of each finger's force-limited position servo, N/m (force clipped to grip_force).
inline constexpr double kFingerServoGain = 2000.0;

}  // namespace lsp::sim
