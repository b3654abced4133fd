#pragma once
// The execution mappings: how the simulated scene becomes a skill's state (Γ of the observed poses and
// the segment's world goal) and how the policy's action becomes a hand command. A skill's record names
// its mapping (SkillRecord::execution); one mapping per way of moving, so a new skill that moves like
// an existing one only names it:
//  - pusher_face: state (x, y, theta) of the pushed body in the goal frame, and the pusher (the closed
//    pads' grasp point) in the frame of the face it is behind: gap, p_y, face. Action (v_n, v_t, f_n):
//    the pusher velocity in face f_n's frame, rotated into the world by the observed yaw; a new face
//    (or a hand that is not at that face) asks for a transfer to it at the same p_y (lift, move, lower).
//  - body_twist: state (x, y, theta) of the body in the goal frame; action (v_x, v_y, omega) in the
//    goal frame moves the body: the hand (gripping the object's top, or holding the hook) gets the
//    body's twist at the grasp point, v_hand = v + omega z x (p_hand - p_body). A hand that does not
//    hold the object (pushed out of it, or closed on nothing) grasps it again where it is.
//  - wall_pivot: state (beta, beta_goal), beta the observed rotation about the wall's horizontal axis
//    (world x) since the segment started; action beta_dot advances a commanded beta whose box pose
//    follows the model's kinematics (the wall edge slides up the wall: common/skills/pivot.hpp), and
//    the hand, holding the box by the two faces parallel to the rotation plane, follows that pose.
//  - hand_pose: state the hand pose in the goal frame (6); action its velocity there: the next skill
//    state s + u dt mapped back to the world (Phi) is the hand's target.
// The distance of a state from the skill's goal is the record's residual.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/sim/world.hpp"
#include "common/skills/frames.hpp"
#include "common/skills/segment_goal.hpp"

namespace lsp::sim {

/// What execution observes (possibly with noise): object pose, hook pose, hand pose.
struct Observation {
  skills::Pose6 object = skills::Pose6::Zero();
  /// Hook corner (x, y) and yaw; and its full pose (lifted or tilted in the hand).
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  skills::Pose6 tool6 = skills::Pose6::Zero();
  HandPose hand;
};

/// The world goal of a segment (written by the step's operator model).
using skills::SegmentGoal;

/// A hand command for one control period.
struct Command {
  HandPose target;
  Eigen::Matrix<double, 5, 1> velocity = Eigen::Matrix<double, 5, 1>::Zero();
  /// Move to `target` by a transfer (lift, move, lower) before going on; with `opening` >= 0 the
  /// fingers open to it on the way (letting go of anything held first), and `grasp` closes them there.
  bool transfer = false;
  double opening = -1.0;
  bool grasp = false;
  /// With `transfer`: instead of lifting, move through these poses in the plane and then to `target`
  /// (a pusher going round the object to another face).
  std::vector<HandPose> via;
  /// With `via`: how far (m) the path keeps clear of the object where it was observed. Once the object
  /// has moved further (a disturbance, a slide still coasting), the path may cross it: the move stops
  /// short and the skill chooses again from what it sees then.
  double via_clearance = 0.0;
};

class SkillExecution {
 public:
  virtual ~SkillExecution() = default;
  /// The skill state for the observation.
  virtual Eigen::VectorXd state(const SimWorld& world, const Observation& obs, const SegmentGoal& goal) const = 0;
  /// The command for action u held for dt; `target` is the hand target of the previous period.
  virtual Command command(const SimWorld& world, const Observation& obs, const SegmentGoal& goal, const Eigen::VectorXd& state,
                          const Eigen::VectorXd& u, double dt, const HandPose& target) const = 0;
  /// The hand pose the segment starts from (reached by a transfer): push at its first face, pull on
  /// top of the object, pivot at the grasp; pick and place start where they are (their caller
  /// decides the approach).
  virtual bool needs_contact() const { return false; }
  virtual HandPose contact(const SimWorld&, const Observation& obs, const SegmentGoal&) const { return obs.hand; }
  /// Gripper opening while making contact and during the segment (0: closed or squeezing).
  virtual double gripper_opening(const SimWorld&) const { return 0.0; }
  /// Where the object's centre is on the table (world x, y) in skill state `state` towards `goal`,
  /// for a mapping whose skill slides the object free over the table, where it can tip over the edge
  /// (push); empty otherwise (a pull presses the object down as it drags it, pick and place hold it).
  virtual std::optional<Eigen::Vector2d> object_on_table(const SegmentGoal&, const Eigen::Ref<const Eigen::RowVectorXd>&) const {
    return std::nullopt;
  }

  /// A start of a trial of the skill alone (lsp-train eval --physics): the world set so that this
  /// mapping observes skill state `state` towards a goal it chooses in the scene (the object resting
  /// at the table's centre; against the wall for a pivot), the object between the pads when the
  /// mapping holds it there (`holding`: place). Returns the goal and the finger command to settle
  /// with, or nothing when the scene cannot show that state (a pivot without a wall).
  struct Stage {
    SegmentGoal goal;
    double fingers = 0.0;
  };
  virtual std::optional<Stage> stage(SimWorld& world, const Eigen::VectorXd& state, bool holding) const = 0;
};

/// The mapping the record of `skill` names; throws std::invalid_argument naming the skill, the
/// mapping and the known mappings (an unknown skill: skills::skill_record's error). The skill's model
/// parameters (Skill::parameters()) give the sizes the mapping needs (push: slider size, pusher
/// radius, gap range).
const SkillExecution& skill_execution(const std::string& skill);
/// pusher_face, body_twist, wall_pivot, hand_pose.
std::vector<std::string> execution_mappings();

/// The pick / place goal the hand should regulate to: `goal.hand`, or with a held body the hand pose
/// that puts the body at goal.held_goal keeping the observed grasp.
skills::Pose6 hand_goal(const Observation& obs, const SegmentGoal& goal);

}  // namespace lsp::sim
