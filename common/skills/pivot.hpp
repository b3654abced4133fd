#pragma once
// PivotSkill: a box pressed against a wall rotates about its floor edge, driven quasi-statically by the
// end effector. Goal-augmented state (beta, beta_goal) in [0, pi/2]^2 (paper Eq. 13), action beta_dot
// (rad/s): beta <- clip(beta + beta_dot dt, 0, pi/2). The reward has no position term (paper Sec. V-A):
// r = -(rho |beta - beta_goal| / l_o + 0.01 |beta_dot|); success is |beta - beta_goal| < 15 degrees.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"

namespace lsp::skills {

/// Centre of a box of half-length l1 and half-height l2 (m), pivoted by beta (rad) about its edge in
/// the wall-floor corner, relative to that corner: (l1 cos b + l2 sin b, l1 sin b + l2 cos b)
/// (x away from the wall, y up). beta = 0: lying on the floor; beta = pi/2: standing against the wall.
Eigen::Vector2d pivot_box_centre(double beta, double l1, double l2);
/// Batched: row p of the result is the centre for beta(p).
Eigen::Matrix<double, Eigen::Dynamic, 2> pivot_box_centre(const Eigen::Ref<const Eigen::VectorXd>& beta, double l1, double l2);

class PivotSkill final : public Skill {
 public:
  enum StateCol { kBeta = 0, kGoal };

  explicit PivotSkill(const nlohmann::json& overrides = {});

  void step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const override;
  void reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const override;
  void goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const override;

  /// Box half-length and half-height, m (for pivot_box_centre).
  double half_length() const { return l1_; }
  double half_height() const { return l2_; }

 private:
  double l1_ = 0.06, l2_ = 0.02;
  double rate_lo_ = -0.5, rate_hi_ = 0.5;
};

}  // namespace lsp::skills
