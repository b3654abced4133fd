#include "common/sim/support_guard.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace lsp::sim {

double outside_table(const SceneSpec& scene, const Eigen::Vector2d& p, double margin) {
  const double dx = std::max({0.0, scene.table_x_lo + margin - p(0), p(0) - (scene.table_x_hi - margin)});
  const double dy = std::max({0.0, scene.table_y_lo + margin - p(1), p(1) - (scene.table_y_hi - margin)});
  return std::hypot(dx, dy);
}

decltype(policy::Lookahead::admissible) support_guard(const SimWorld& world, const SkillExecution& mapping, const SegmentGoal& goal) {
  // The skill frame's origin is the goal: where the goal has the object, if the mapping says.
  const std::optional<Eigen::Vector2d> goal_xy = mapping.object_on_table(goal, Eigen::RowVectorXd::Zero(3));
  if (!goal_xy) return {};
  const SceneSpec& scene = world.spec();
  const double margin = scene.physics.friction_table_object * std::max(0.0, world.object_pose()(2) - scene.table_z);
  const double at_goal = outside_table(scene, *goal_xy, margin);
  return [&mapping, scene, goal, margin, at_goal](const Eigen::Ref<const Eigen::RowVectorXd>& state,
                                                  const Eigen::Ref<const Eigen::RowVectorXd>& next) {
    const Eigen::Vector2d now = *mapping.object_on_table(goal, state);
    const Eigen::Vector2d then = *mapping.object_on_table(goal, next);
    return outside_table(scene, then + (then - now), margin) <= std::max(outside_table(scene, now, margin), at_goal);
  };
}

}  // namespace lsp::sim
