#pragma once
// The support guard: the step constraint that keeps the object on the table while a skill slides it
// (policy::Lookahead::admissible). The skills' models have no table edge; a push that corrects a
// disturbed object at its overhang would otherwise push it over the edge.

#include <Eigen/Core>

#include "common/policy/tt_policy.hpp"
#include "common/sim/skill_execution.hpp"
#include "common/sim/world.hpp"

namespace lsp::sim {

/// How far (m) the point p lies outside the table's top shrunk by `margin` on every side (0 inside).
double outside_table(const SceneSpec& scene, const Eigen::Vector2d& p, double margin);

/// The constraint for a segment of `mapping` towards `goal` in `world` as it is now. An object slid
/// by a force at height h above the table on friction mu presses on the table mu h ahead of its
/// centre (the moment of the force about the ground), and tips once that point leaves the table: so
/// the centre must stay mu h inside the edges (mu: the physics section's table-object friction, what
/// the robot believes; h: the object's centre now, where the pusher presses). A step is allowed when
/// the centre, carried on past the predicted next state by as far again as the step moves it (the
/// slack for the model's error over one step), ends no further outside that region than it is now or
/// than the goal has it. Empty when the mapping does not say where the object lies. Refers to
/// `mapping` (a registry entry, alive for the program) and copies the rest.
decltype(policy::Lookahead::admissible) support_guard(const SimWorld& world, const SkillExecution& mapping, const SegmentGoal& goal);

}  // namespace lsp::sim
