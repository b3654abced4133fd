#include "common/skills/frames.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "common/skills/registry.hpp"
#include "common/skills/skill.hpp"

namespace lsp::skills {
namespace {

void check(const tt::PointBatch& a, int cols_a, const tt::PointBatch& g, int cols_g, const char* what) {
  if (a.cols() != cols_a || g.cols() != cols_g)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(cols_a) + " and " + std::to_string(cols_g) +
                                " columns, got " + std::to_string(a.cols()) + " and " + std::to_string(g.cols()));
  if (g.rows() != a.rows() && g.rows() != 1)
    throw std::invalid_argument(std::string(what) + ": goal batch has " + std::to_string(g.rows()) + " rows; expected 1 or " + std::to_string(a.rows()));
}

Eigen::Index goal_row(const tt::PointBatch& g, Eigen::Index p) { return g.rows() == 1 ? 0 : p; }

template <class F>
tt::PointBatch map_se3(const tt::PointBatch& a, const tt::PointBatch& g, const char* what, F f) {
  check(a, 6, g, 6, what);
  tt::PointBatch out(a.rows(), 6);
  for (Eigen::Index p = 0; p < a.rows(); ++p)
    out.row(p) = f(Pose6(a.row(p).transpose()), Pose6(g.row(goal_row(g, p)).transpose())).transpose();
  return out;
}

}  // namespace

Eigen::Vector3d se2_in_frame(const Eigen::Vector3d& pose, const Eigen::Vector3d& frame) {
  const double c = std::cos(frame(2)), s = std::sin(frame(2));
  const double dx = pose(0) - frame(0), dy = pose(1) - frame(1);
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(pose(2) - frame(2))};
}

Eigen::Vector3d se2_from_frame(const Eigen::Vector3d& rel, const Eigen::Vector3d& frame) {
  const double c = std::cos(frame(2)), s = std::sin(frame(2));
  return {frame(0) + c * rel(0) - s * rel(1), frame(1) + s * rel(0) + c * rel(1), wrap_angle(frame(2) + rel(2))};
}

Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw) {
  // Rz(yaw) Ry(pitch) Rx(roll) written out: three sin/cos pairs and no quaternion round trip (the
  // planner calls this millions of times per plan); equal to the AngleAxis product up to round-off.
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  // Below this cos(pitch) the roll/yaw split is lost in round-off; only their combination is defined.
  if (cp < 1e-12) return {wrap_angle(std::atan2(-R(1, 2), R(1, 1))), pitch, 0.0};
  return {wrap_angle(std::atan2(R(2, 1), R(2, 2))), pitch, wrap_angle(std::atan2(R(1, 0), R(0, 0)))};
}

Pose6 se3_in_frame(const Pose6& pose, const Pose6& frame) {
  const Eigen::Matrix3d Rf = rotation_rpy(frame(3), frame(4), frame(5));
  const Eigen::Matrix3d Rp = rotation_rpy(pose(3), pose(4), pose(5));
  Pose6 out;
  out.head<3>() = Rf.transpose() * (pose.head<3>() - frame.head<3>());
  out.tail<3>() = rpy_of(Rf.transpose() * Rp);
  return out;
}

Pose6 pose_in_frame(const Pose6& pose, const Pose6& frame) {
  if (pose(3) == 0.0 && pose(4) == 0.0 && frame(3) == 0.0 && frame(4) == 0.0) {
    const Eigen::Vector3d r = se2_in_frame(Eigen::Vector3d(pose(0), pose(1), pose(5)), Eigen::Vector3d(frame(0), frame(1), frame(5)));
    Pose6 out;
    out << r(0), r(1), pose(2) - frame(2), 0.0, 0.0, r(2);
    return out;
  }
  return se3_in_frame(pose, frame);
}

double rotation_about_x(const Pose6& from, const Pose6& to) {
  const Eigen::Matrix3d R = rotation_rpy(to(3), to(4), to(5)) * rotation_rpy(from(3), from(4), from(5)).transpose();
  return std::atan2(R(2, 1), R(1, 1));
}

double heading_on_rest(const Pose6& pose, double roll, double pitch) {
  const Eigen::Matrix3d M = rotation_rpy(pose(3), pose(4), pose(5)) * rotation_rpy(roll, pitch, 0.0).transpose();
  return std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1));
}

Pose6 se3_from_frame(const Pose6& rel, const Pose6& frame) {
  const Eigen::Matrix3d Rf = rotation_rpy(frame(3), frame(4), frame(5));
  const Eigen::Matrix3d Rr = rotation_rpy(rel(3), rel(4), rel(5));
  Pose6 out;
  out.head<3>() = frame.head<3>() + Rf * rel.head<3>();
  out.tail<3>() = rpy_of(Rf * Rr);
  return out;
}

tt::PointBatch gamma_push(const tt::PointBatch& start, const tt::PointBatch& goal, const PushContact& contact) {
  check(start, 3, goal, 3, "gamma_push");
  if (!(contact.gap_m >= 0) || contact.face < 0 || contact.face > 3)
    throw std::invalid_argument("gamma_push: contact needs gap_m >= 0 and face in {0, 1, 2, 3}, got gap_m = " +
                                std::to_string(contact.gap_m) + ", face = " + std::to_string(contact.face));
  tt::PointBatch out(start.rows(), 6);
  for (Eigen::Index p = 0; p < start.rows(); ++p) {
    out.row(p).head<3>() = se2_in_frame(start.row(p).transpose(), goal.row(goal_row(goal, p)).transpose()).transpose();
    out(p, 3) = contact.gap_m;
    out(p, 4) = contact.p_y_m;
    out(p, 5) = contact.face;
  }
  return out;
}

tt::PointBatch phi_push(const tt::PointBatch& state, const tt::PointBatch& goal) {
  check(state, 6, goal, 3, "phi_push");
  tt::PointBatch out(state.rows(), 3);
  for (Eigen::Index p = 0; p < state.rows(); ++p)
    out.row(p) = se2_from_frame(state.row(p).head<3>().transpose(), goal.row(goal_row(goal, p)).transpose()).transpose();
  return out;
}

tt::PointBatch gamma_pull(const tt::PointBatch& start, const tt::PointBatch& goal) {
  check(start, 3, goal, 3, "gamma_pull");
  tt::PointBatch out(start.rows(), 3);
  for (Eigen::Index p = 0; p < start.rows(); ++p)
    out.row(p) = se2_in_frame(start.row(p).transpose(), goal.row(goal_row(goal, p)).transpose()).transpose();
  return out;
}

tt::PointBatch phi_pull(const tt::PointBatch& state, const tt::PointBatch& goal) {
  check(state, 3, goal, 3, "phi_pull");
  tt::PointBatch out(state.rows(), 3);
  for (Eigen::Index p = 0; p < state.rows(); ++p)
    out.row(p) = se2_from_frame(state.row(p).transpose(), goal.row(goal_row(goal, p)).transpose()).transpose();
  return out;
}

tt::PointBatch gamma_pivot(const tt::PointBatch& start, const tt::PointBatch& goal) {
  check(start, 1, goal, 1, "gamma_pivot");
  tt::PointBatch out(start.rows(), 2);
  for (Eigen::Index p = 0; p < start.rows(); ++p) {
    out(p, 0) = start(p, 0);
    out(p, 1) = goal(goal_row(goal, p), 0);
  }
  return out;
}

tt::PointBatch phi_pivot(const tt::PointBatch& state, const tt::PointBatch& goal) {
  check(state, 2, goal, 1, "phi_pivot");
  return state.leftCols(1);
}

tt::PointBatch gamma_pick(const tt::PointBatch& start, const tt::PointBatch& goal) {
  return map_se3(start, goal, "gamma_pick", [](const Pose6& s, const Pose6& g) { return se3_in_frame(s, g); });
}

tt::PointBatch phi_pick(const tt::PointBatch& state, const tt::PointBatch& goal) {
  return map_se3(state, goal, "phi_pick", [](const Pose6& s, const Pose6& g) { return se3_from_frame(s, g); });
}

tt::PointBatch gamma_place(const tt::PointBatch& start, const tt::PointBatch& goal) {
  return map_se3(start, goal, "gamma_place", [](const Pose6& s, const Pose6& g) { return se3_in_frame(s, g); });
}

tt::PointBatch phi_place(const tt::PointBatch& state, const tt::PointBatch& goal) {
  return map_se3(state, goal, "phi_place", [](const Pose6& s, const Pose6& g) { return se3_from_frame(s, g); });
}

int long_horizon_dims(const std::string& skill) { return skill_record(skill).world_dims; }

namespace {
tt::PointBatch map_rows(const SkillRecord& r, const RowMap& f, const tt::PointBatch& in, int in_cols, const tt::PointBatch& goal, int out_cols,
                        const std::string& what) {
  check(in, in_cols, goal, r.world_dims, what.c_str());
  tt::PointBatch out = tt::PointBatch::Zero(in.rows(), out_cols);
  for (Eigen::Index p = 0; p < in.rows(); ++p) f(&in(p, 0), &goal(goal_row(goal, p), 0), &out(p, 0));
  return out;
}
}  // namespace

tt::PointBatch skill_gamma(const std::string& skill, const tt::PointBatch& start, const tt::PointBatch& goal) {
  const SkillRecord& r = skill_record(skill);
  return map_rows(r, r.gamma, start, r.world_dims, goal, r.state_dims, "gamma of " + skill);
}

tt::PointBatch skill_phi(const std::string& skill, const tt::PointBatch& state, const tt::PointBatch& goal) {
  const SkillRecord& r = skill_record(skill);
  return map_rows(r, r.phi, state, r.state_dims, goal, r.world_dims, "phi of " + skill);
}

}  // namespace lsp::skills
