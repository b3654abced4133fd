#pragma once
// What the operator models share: box extents in the world, hinge penalties for the scene's
// constraints, and 6-D poses read from and written to a configuration row.

#include <cmath>

#include <Eigen/Core>

#include "common/skills/frames.hpp"
#include "common/skills/skill.hpp"
#include "planner/core/geometry.hpp"

namespace lsp::planner::kinematics {


/// Half extents of a box of full size `size` along the world axes for orientation (roll, pitch, yaw).
inline Eigen::Vector3d half_extents(const Eigen::Vector3d& size, double roll, double pitch, double yaw) {
  if (roll == 0.0 && pitch == 0.0) {  // flat on the table: one sin/cos instead of a rotation matrix
    const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
    return {0.5 * (c * size(0) + s * size(1)), 0.5 * (s * size(0) + c * size(1)), 0.5 * size(2)};
  }
  const Eigen::Matrix3d R = skills::rotation_rpy(roll, pitch, yaw);
  return 0.5 * (R.cwiseAbs() * size);
}

inline double hinge(double v) { return v > 0.0 ? v : 0.0; }

/// How far (x, y) is outside the robot's reach disc, m.
inline double reach_violation(const Scene& s, double x, double y) {
  const double dx = x - s.base_x, dy = y - s.base_y;
  return hinge(std::sqrt(dx * dx + dy * dy) - s.reach);
}

/// How far (x, y) is off the table, m (summed over the four sides).
inline double table_violation(const Scene& s, double x, double y) {
  return hinge(s.table_x_lo - x) + hinge(x - s.table_x_hi) + hinge(s.table_y_lo - y) + hinge(y - s.table_y_hi);
}

inline skills::Pose6 pose6(const double* p) {
  skills::Pose6 out;
  for (int i = 0; i < 6; ++i) out(i) = p[i];
  return out;
}

inline void set_pose(double* dst, const skills::Pose6& p) {
  for (int i = 0; i < 6; ++i) dst[i] = p(i);
}

/// The hook's pose on the table from its planar pose in configuration x (tool x, y, yaw).
inline skills::Pose6 tool_pose6(const double* x, double table_z) {
  skills::Pose6 t;
  t << x[kTx], x[kTy], table_z, 0.0, 0.0, x[kTyaw];
  return t;
}

}  // namespace lsp::planner::kinematics
