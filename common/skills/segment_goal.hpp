#pragma once
// SegmentGoal: the world goal of one skill segment when a plan is executed, and what the segment acts
// on. An operator model writes it (planner/core/operators/), the skill's execution mapping reads it
// (common/sim/skill_execution.hpp); it is plain data, so neither needs the other's code.

#include <Eigen/Core>

#include "common/skills/frames.hpp"

namespace lsp::skills {

struct SegmentGoal {
  enum class Body { object, tool, hand };
  /// Planar regulation (push, pull): the body whose planar pose (x, y, yaw) is regulated to `planar`.
  Body body = Body::object;
  Eigen::Vector3d planar = Eigen::Vector3d::Zero();
  /// The roll and pitch of the object's planned orientation: the face it lies on, against which its
  /// planar yaw is measured (skills::heading_on_rest), so a box on a side face has a heading too.
  Eigen::Vector2d rest = Eigen::Vector2d::Zero();
  /// Pose regulation (pick, place): the hand's goal pose.
  Pose6 hand = Pose6::Zero();
  /// Pose regulation carrying something (`held` object or tool; hand: nothing): the held body, not
  /// the hand, is regulated to `held_goal`. The hand's goal is held_goal composed with the hand's pose
  /// in the held body's frame as observed now, so a grasp that is not the planned one (re-anchored,
  /// slipped or tilted in the pads) still puts the body where the plan has it.
  Body held = Body::hand;
  Pose6 held_goal = Pose6::Zero();
  /// Rotation against the wall (pivot): goal angle, rad, and the object pose when it started (beta = 0).
  double beta_goal = 0.0;
  Pose6 pivot_start = Pose6::Zero();
};

}  // namespace lsp::skills
