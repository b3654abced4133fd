#include "common/skills/pivot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lsp::skills {

Eigen::Vector2d pivot_box_centre(double beta, double l1, double l2) {
  const double c = std::cos(beta), s = std::sin(beta);
  return {l1 * c + l2 * s, l1 * s + l2 * c};
}

Eigen::Matrix<double, Eigen::Dynamic, 2> pivot_box_centre(const Eigen::Ref<const Eigen::VectorXd>& beta, double l1, double l2) {
  Eigen::Matrix<double, Eigen::Dynamic, 2> out(beta.size(), 2);
  for (Eigen::Index p = 0; p < beta.size(); ++p) out.row(p) = pivot_box_centre(beta(p), l1, l2).transpose();
  return out;
}

PivotSkill::PivotSkill(const nlohmann::json& o)
    : Skill("pivot", 0.1, "LSP choice: dt = 0.1 s (a quarter turn takes >= 32 steps at the rate bound)", 1.0) {
  params_.add("box_half_length", 0.06, "m", "REFERENCE.md / TTPI reference pivoting example: block 0.12 m long (l1 = 0.06 m)", 0.0, 1.0, true, false);
  params_.add("box_half_height", 0.02, "m", "REFERENCE.md / TTPI reference pivoting example: block 0.04 m high (l2 = 0.02 m)", 0.0, 1.0, true, false);
  const char* beta_src = "paper Sec. V-A / REFERENCE.md: beta in [0, pi/2] (bounds fixed); nodes: LSP default";
  params_.add_state_axis(AxisSpec::continuous("beta", "rad", beta_src, 0.0, 0.5 * kPi, 101, true));
  params_.add_state_axis(AxisSpec::continuous("beta_goal", "rad", beta_src, 0.0, 0.5 * kPi, 101, true));
  params_.add_action_axis(AxisSpec::continuous("beta_dot", "rad/s", "LSP choice: |beta_dot| <= 0.5 rad/s (end-effector rate bound)", -0.5, 0.5, 51, false, -10.0, 10.0));
  params_.apply_scalars(o);
  params_.apply_axes(o);
  finish();
  l1_ = params_.get("box_half_length");
  l2_ = params_.get("box_half_height");
  rate_lo_ = action_grid().axis(0).lo();
  rate_hi_ = action_grid().axis(0).hi();
}

void PivotSkill::step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const {
  check_batch(x, u);
  if (x_next.rows() != x.rows() || x_next.cols() != x.cols()) x_next.resize(x.rows(), x.cols());
  const double hi = 0.5 * kPi;
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    const double rate = std::clamp(u(p, 0), rate_lo_, rate_hi_);
    const double beta = x(p, kBeta), goal = x(p, kGoal);
    x_next(p, kBeta) = std::clamp(beta + rate * dt(), 0.0, hi);
    x_next(p, kGoal) = std::clamp(goal, 0.0, hi);
  }
}

void PivotSkill::reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const {
  check_batch(x, u);
  if (r.size() != x.rows()) throw std::invalid_argument("pivot: reward vector has " + std::to_string(r.size()) + " entries, expected " + std::to_string(x.rows()));
  for (Eigen::Index p = 0; p < x.rows(); ++p) r(p) = -cost(0.0, std::abs(x(p, kBeta) - x(p, kGoal)), std::abs(u(p, 0)));
}

void PivotSkill::goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const {
  check_rows(x, 2, "state");
  check_error_sizes(x, position_m, orientation_rad);
  position_m.setZero();
  orientation_rad = (x.col(kBeta) - x.col(kGoal)).cwiseAbs();
}

}  // namespace lsp::skills
