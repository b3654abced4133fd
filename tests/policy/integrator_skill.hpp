#pragma once
// A test skill whose dynamics land on grid nodes: a 2-D integrator x <- clip(x + v dt) on [-1, 1]^2 with
// velocities {-h/dt, 0, h/dt} (h the node spacing), reward -(|x| + |y| + w (|v_x| + |v_y|)). Exact
// value iteration on its grid is cheap, so TTPI can be checked against it.

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"

namespace lsp::test {

class IntegratorSkill final : public skills::Skill {
 public:
  /// nodes per state axis (odd: 0 is a node), gamma the discount.
  IntegratorSkill(int nodes, double gamma, double action_weight = 0.01) : Skill("integrator", 0.1, "test", 1.0), w_(action_weight) {
    h_ = 2.0 / (nodes - 1);
    const double v = h_ / 0.1;
    params_.add_state_axis(skills::AxisSpec::continuous("x", "m", "test", -1.0, 1.0, nodes));
    params_.add_state_axis(skills::AxisSpec::continuous("y", "m", "test", -1.0, 1.0, nodes));
    params_.add_action_axis(skills::AxisSpec::continuous("v_x", "m/s", "test", -v, v, 3));
    params_.add_action_axis(skills::AxisSpec::continuous("v_y", "m/s", "test", -v, v, 3));
    params_.apply_scalars({{"gamma", gamma}});
    finish();
  }

  void step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const override {
    check_batch(x, u);
    tt::PointBatch out = (x + dt() * u).cwiseMax(-1.0).cwiseMin(1.0);
    x_next = std::move(out);
  }
  void reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const override {
    check_batch(x, u);
    r = -(x.cwiseAbs().rowwise().sum() + w_ * u.cwiseAbs().rowwise().sum());
  }
  void goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const override {
    check_error_sizes(x, position_m, orientation_rad);
    position_m = x.rowwise().norm();
    orientation_rad.setZero();
  }

  /// Node spacing, m.
  double spacing() const { return h_; }

 private:
  double h_ = 0.1;
  double w_ = 0.01;
};

}  // namespace lsp::test
