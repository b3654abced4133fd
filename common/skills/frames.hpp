#pragma once
// Domain maps between the long-horizon state and each skill's own frame (paper Eq. 12-13):
// Gamma(start, goal) gives the skill state whose regulation to the skill origin carries `start` to
// `goal`; Phi(skill state, goal) gives back the long-horizon degrees of freedom the skill moves.
//
// Push, pull, pick, place: the skill state is the pose of the start expressed in the goal frame,
// T_goal^-1 T_start, rather than the plain difference phi(start) - phi(goal) of Eq. 12. The two agree
// when the goal has zero orientation; otherwise the plain difference pairs a relative heading with a
// position offset in world axes, which is not a pose in any frame: the skill's dynamics (pushing along
// the slider's own axes, rotations about the object) would then act along the wrong directions. The
// planar contact dynamics and the velocity kinematics are invariant under rigid motions of the world,
// so the relative pose is an exactly equivalent regulation problem, with the same distances and
// relative angles, hence the same value. (Push actions live in the face frame, so they need no
// mapping; pull/pick/place velocities are in the skill frame = the goal frame: a world executor
// rotates them by the goal orientation.)
// Pivot: the goal-augmented concatenation (beta_start, beta_goal) of Eq. 13.
//
// Batches: row p of `start` pairs with row p of `goal`; a single-row goal is used for every start.
// Angles are wrapped to (-pi, pi]. Nothing is clipped to the skill box: the caller (the planner)
// decides what a state outside the trained box means.

#include <string>

#include <Eigen/Core>

#include "common/tt/grid.hpp"

namespace lsp::skills {

/// Planar pose (x, y, theta) of `pose` expressed in `frame` (both in world coordinates).
Eigen::Vector3d se2_in_frame(const Eigen::Vector3d& pose, const Eigen::Vector3d& frame);
/// Inverse of se2_in_frame: world pose of the relative pose `rel` given in `frame`.
Eigen::Vector3d se2_from_frame(const Eigen::Vector3d& rel, const Eigen::Vector3d& frame);

/// Spatial pose (x, y, z, alpha, beta, theta): position and roll-pitch-yaw, R = Rz(theta) Ry(beta) Rx(alpha).
using Pose6 = Eigen::Matrix<double, 6, 1>;
Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw);
/// Roll, pitch, yaw of R, canonical: pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi]; at gimbal lock
/// (|pitch| = pi/2) yaw is set to 0.
Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R);
Pose6 se3_in_frame(const Pose6& pose, const Pose6& frame);
Pose6 se3_from_frame(const Pose6& rel, const Pose6& frame);
/// se3_in_frame, with a fast path when neither pose has roll or pitch (then the relative pose is
/// planar: the SE(2) map plus the height difference, 2 sin/cos and no atan2). What Γ of pick and place
/// use: the planner evaluates it millions of times per plan.
Pose6 pose_in_frame(const Pose6& pose, const Pose6& frame);
/// Rotation angle about world x that turns the orientation of `from` into that of `to`, rad (the
/// angle a box pivoting against a wall parallel to x has turned).
double rotation_about_x(const Pose6& from, const Pose6& to);
/// Heading of a body lying on the face that (roll, pitch) puts down: theta with `pose`'s orientation
/// = Rz(theta) Ry(pitch) Rx(roll) (the planner's planar yaw of a resting box), the rotation about
/// world z of its orientation relative to that rest, any tilt dropped. Unlike pose(5) it is
/// well-conditioned on a side face (|pitch| = pi/2), where roll-pitch-yaw splits one turn about the
/// vertical between roll and yaw arbitrarily.
double heading_on_rest(const Pose6& pose, double roll, double pitch);

/// Where the pusher starts on the slider for Gamma_push (the pose maps do not fix it).
struct PushContact {
  double gap_m = 0.0;  ///< distance from the face along its normal, m, >= 0
  double p_y_m = 0.0;  ///< position along the face, m
  int face = 0;        ///< face index in {0, 1, 2, 3}
};

/// Push: start/goal slider poses (N x 3) -> skill states (x, y, theta, gap, p_y, f_c) (N x 6).
tt::PointBatch gamma_push(const tt::PointBatch& start, const tt::PointBatch& goal, const PushContact& contact = {});
/// Push: skill states (N x 6) and goal poses -> world slider poses (N x 3).
tt::PointBatch phi_push(const tt::PointBatch& state, const tt::PointBatch& goal);
/// Pull: object poses (N x 3) <-> skill states (x, y, theta) (N x 3).
tt::PointBatch gamma_pull(const tt::PointBatch& start, const tt::PointBatch& goal);
tt::PointBatch phi_pull(const tt::PointBatch& state, const tt::PointBatch& goal);
/// Pivot: start and goal angles beta (N x 1) -> (beta, beta_goal) (N x 2); Phi returns beta (N x 1).
tt::PointBatch gamma_pivot(const tt::PointBatch& start, const tt::PointBatch& goal);
tt::PointBatch phi_pivot(const tt::PointBatch& state, const tt::PointBatch& goal);
/// Pick / place: end-effector pose and target pose (N x 6) <-> end-effector pose in the target frame.
tt::PointBatch gamma_pick(const tt::PointBatch& start, const tt::PointBatch& goal);
tt::PointBatch phi_pick(const tt::PointBatch& state, const tt::PointBatch& goal);
tt::PointBatch gamma_place(const tt::PointBatch& start, const tt::PointBatch& goal);
tt::PointBatch phi_place(const tt::PointBatch& state, const tt::PointBatch& goal);

/// Number of long-horizon degrees of freedom a registered skill acts on (its record's world_dims).
/// Throws std::invalid_argument for an unknown name.
int long_horizon_dims(const std::string& skill);
/// Gamma / Phi of a registered skill (its record's, row by row; push gets the default contact).
tt::PointBatch skill_gamma(const std::string& skill, const tt::PointBatch& start, const tt::PointBatch& goal);
tt::PointBatch skill_phi(const std::string& skill, const tt::PointBatch& state, const tt::PointBatch& goal);

}  // namespace lsp::skills
