#pragma once
// The execution mapping of each skill: how the simulated scene becomes the skill's state (Gamma of the
// observed poses and the segment's world goal) and how the policy's action becomes a hand command.
// One table entry per skill (skill_execution(name)); the skill's record takes it over when the skills
// registry has a place for it.
//  - push: state (x, y, theta) of the pushed body in the goal frame, and the pusher (the closed pads'
//    grasp point) in the frame of the face it is behind: gap, p_y, face. Action (v_n, v_t, f_n): the
//    pusher velocity in face f_n's frame, rotated into the world by the observed yaw; a new face (or a
//    hand that is not at that face) asks for a transfer to it at the same p_y (lift, move, lower).
//  - pull: state (x, y, theta) of the body in the goal frame; action (v_x, v_y, omega) in the goal
//    frame moves the body: the hand (pressed on the object's top, or holding the hook) gets the body's
//    twist at the grasp point, v_hand = v + omega z x (p_hand - p_body).
//  - pivot: state (beta, beta_goal), beta the observed rotation about the wall's horizontal axis (world
//    x) since the segment started; action beta_dot advances a commanded beta whose box pose follows the
//    model's kinematics (the wall edge slides up the wall: common/skills/pivot.hpp), and the hand,
//    holding the box by the two faces parallel to the rotation plane, follows that pose.
//  - pick, place: state the hand pose in the goal frame (6); action its velocity there: the next skill
//    state s + u dt mapped back to the world (Phi) is the hand's target.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/sim/world.hpp"
#include "common/skills/frames.hpp"

namespace lsp::sim {

/// What execution observes (possibly with noise): object pose, hook pose, hand pose.
struct Observation {
  skills::Pose6 object = skills::Pose6::Zero();
  /// Hook corner (x, y) and yaw; and its full pose (lifted or tilted in the hand).
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  skills::Pose6 tool6 = skills::Pose6::Zero();
  HandPose hand;
};

/// The world goal of one skill segment and what it acts on.
struct SegmentGoal {
  enum class Body { object, tool, hand };
  /// push / pull: the body whose planar pose (x, y, yaw) is regulated to `planar`.
  Body body = Body::object;
  Eigen::Vector3d planar = Eigen::Vector3d::Zero();
  /// pick / place: the hand's goal pose.
  skills::Pose6 hand = skills::Pose6::Zero();
  /// pick / place carrying something (`held` object or tool; hand: nothing): the held body, not the
  /// hand, is regulated to `held_goal`. The hand's goal is held_goal composed with the hand's pose in
  /// the held body's frame as observed now, so a grasp that is not the planned one (re-anchored,
  /// slipped or tilted in the pads) still puts the body where the plan has it.
  Body held = Body::hand;
  skills::Pose6 held_goal = skills::Pose6::Zero();
  /// pivot: goal angle, rad, and the object pose when the pivot started (beta = 0).
  double beta_goal = 0.0;
  skills::Pose6 pivot_start = skills::Pose6::Zero();
};

/// A hand command for one control period.
struct Command {
  HandPose target;
  Eigen::Matrix<double, 5, 1> velocity = Eigen::Matrix<double, 5, 1>::Zero();
  /// Move to `target` by a transfer (lift, move, lower) before going on.
  bool transfer = false;
};

class SkillExecution {
 public:
  virtual ~SkillExecution() = default;
  /// The skill state for the observation.
  virtual Eigen::VectorXd state(const SimWorld& world, const Observation& obs, const SegmentGoal& goal) const = 0;
  /// The command for action u held for dt; `target` is the hand target of the previous period.
  virtual Command command(const SimWorld& world, const Observation& obs, const SegmentGoal& goal, const Eigen::VectorXd& state,
                          const Eigen::VectorXd& u, double dt, const HandPose& target) const = 0;
  /// Distance of a skill state from the skill's goal: positions (m) and angles (rad) in one norm.
  virtual double residual(const Eigen::VectorXd& state) const = 0;
  /// The hand pose the segment starts from (reached by a transfer): push at its first face, pull on
  /// top of the object, pivot at the grasp; pick and place start where they are (their caller
  /// decides the approach).
  virtual bool needs_contact() const { return false; }
  virtual HandPose contact(const SimWorld&, const Observation& obs, const SegmentGoal&) const { return obs.hand; }
  /// Gripper opening while making contact and during the segment (0: closed or squeezing).
  virtual double gripper_opening(const SimWorld&) const { return 0.0; }
};

/// The mapping of a skill by name (push, pull, pivot, pick, place); throws std::invalid_argument naming
/// the skill and the known ones. The skill's model parameters (Skill::parameters()) give the sizes the
/// mapping needs (push: slider size, pusher radius, gap range).
const SkillExecution& skill_execution(const std::string& skill);
std::vector<std::string> executable_skills();

/// The pick / place goal the hand should regulate to: `goal.hand`, or with a held body the hand pose
/// that puts the body at goal.held_goal keeping the observed grasp.
skills::Pose6 hand_goal(const Observation& obs, const SegmentGoal& goal);

/// Rotation angle about world x from `start` to `now` (both object poses): the pivot's beta.
double pivot_angle(const skills::Pose6& start, const skills::Pose6& now);

}  // namespace lsp::sim
