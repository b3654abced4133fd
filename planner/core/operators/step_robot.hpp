#pragma once
// StepRobot: what an operator model may ask of the robot when one of its steps is executed — the
// poses observed as the step started, the gripper, and running the step's skill towards a world goal.
// The model decides the segments, their goals and the gripper (OperatorModel::execute); the robot
// (planner/execution: the MuJoCo scene) runs them, so the models need no simulator code.

#include <Eigen/Core>

#include "common/skills/frames.hpp"
#include "common/skills/segment_goal.hpp"

namespace lsp::planner {

/// How the hand gets to where a segment starts.
enum class Approach {
  none,          ///< from where it is
  skill_contact, ///< to the contact the skill's execution mapping asks for (push at its face, pull on top, pivot at the grasp)
  open_hand,     ///< stand off along the approach axis with the fingers open (a grasp follows)
  holding,       ///< stand off along the approach axis keeping what it holds
};

class StepRobot {
 public:
  virtual ~StepRobot() = default;
  /// The object's pose and the hook's planar pose (x, y, yaw) observed when the step started.
  virtual const skills::Pose6& object_at_start() const = 0;
  virtual const Eigen::Vector3d& tool_at_start() const = 0;
  /// Of `grasp` and the same grasp a half turn about its approach axis, the one nearer the hand now.
  virtual skills::Pose6 reachable_grasp(const skills::Pose6& grasp) const = 0;
  /// Closes (open = false) or opens the gripper and waits `seconds`; false when the step has failed.
  virtual bool grip(bool open, double seconds) = 0;
  /// Runs the step's skill closed-loop towards `goal` after `approach` (nothing once the step failed).
  virtual void segment(const skills::SegmentGoal& goal, Approach approach) = 0;
};

}  // namespace lsp::planner
