#pragma once
// VelocitySkill: a pose driven directly by bounded velocities (the end effector holds the object or is
// the regulated body), explicit Euler, positions clipped to the box and angles wrapped to (-pi, pi].
//  - pull:  SE(2) pose (x, y, theta), action (v_x, v_y, omega) in the skill frame (paper Sec. V-A).
//  - pick, place: end-effector pose (x, y, z, alpha, beta, theta) (roll, pitch, yaw), action its
//    Cartesian velocity (v_x, v_y, v_z, alpha_dot, beta_dot, theta_dot); the object sits at the origin.
//    The two share the dynamics but are separate skills (each has its own model and name).
// Reward: -(||p|| / l_p + rho ||wrapped angles|| / l_o + 0.01 ||u||), rho = 1 (paper Eq. 10-11).

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"

namespace lsp::skills {

class VelocitySkill final : public Skill {
 public:
  /// planar: SE(2) pose (x, y, theta); spatial: SE(3) pose (x, y, z, alpha, beta, theta).
  enum class Space { planar, spatial };
  /// `name` is the skill's (its record's) name.
  VelocitySkill(const std::string& name, Space space, const nlohmann::json& overrides = {});

  void step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const override;
  void reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const override;
  void goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const override;

  /// Number of position coordinates (2 or 3); the remaining state coordinates are angles.
  int positions() const { return n_pos_; }

 private:
  /// Row p's position error ||p|| and orientation error ||wrapped angles||.
  std::pair<double, double> row_errors(const tt::PointBatch& x, Eigen::Index p) const;

  int n_pos_ = 2;
  int n_ang_ = 1;
  Eigen::VectorXd lo_, hi_, ulo_, uhi_;  // state and action boxes
};

}  // namespace lsp::skills
