#include "common/skills/velocity_skill.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <stdexcept>

namespace lsp::skills {

VelocitySkill::VelocitySkill(const std::string& name, Space space, const nlohmann::json& o)
    : Skill(name, 0.1, "LSP choice: dt = 0.1 s (crossing the 1 m box at the speed bound takes >= 10 s = 100 steps, ~ the 1/(1 - gamma) horizon)", 1.0) {
  const bool planar = space == Space::planar;
  n_pos_ = planar ? 2 : 3;
  n_ang_ = planar ? 1 : 3;
  const int n_state = planar ? 101 : 51;
  const int n_action = planar ? 21 : 11;
  const char* pos_src = "paper Sec. V-A: positions in [-0.5, 0.5] m; nodes: LSP default (odd, so 0 is a node)";
  const char* ang_src = "paper Sec. V-A: orientations in [-pi, pi] (periodic, bounds fixed); nodes: LSP default";
  const char* v_src = "LSP choice: |v| <= 0.1 m/s per axis (REFERENCE.md pushing speeds 0.05-0.1 m/s)";
  const char* w_src = "LSP choice: |omega| <= pi/4 rad/s per axis (a half turn in 4 s)";
  const char* pos_names[] = {"x", "y", "z"};
  const char* ang_names[] = {"alpha", "beta", "theta"};
  const char* vel_names[] = {"v_x", "v_y", "v_z"};
  const char* rate_names[] = {"alpha_dot", "beta_dot", "theta_dot"};
  for (int k = 0; k < n_pos_; ++k) params_.add_state_axis(AxisSpec::continuous(pos_names[k], "m", pos_src, -0.5, 0.5, n_state));
  for (int k = 0; k < n_ang_; ++k)
    params_.add_state_axis(AxisSpec::continuous(planar ? "theta" : ang_names[k], "rad", ang_src, -kPi, kPi, n_state, true));
  for (int k = 0; k < n_pos_; ++k) params_.add_action_axis(AxisSpec::continuous(vel_names[k], "m/s", v_src, -0.1, 0.1, n_action, false, -10.0, 10.0));
  for (int k = 0; k < n_ang_; ++k)
    params_.add_action_axis(AxisSpec::continuous(planar ? "omega" : rate_names[k], "rad/s", w_src, -0.25 * kPi, 0.25 * kPi, n_action, false, -100.0, 100.0));
  params_.apply_scalars(o);
  params_.apply_axes(o);
  finish();
  const int d = n_pos_ + n_ang_;
  lo_.resize(d);
  hi_.resize(d);
  ulo_.resize(d);
  uhi_.resize(d);
  for (int k = 0; k < d; ++k) {
    lo_(k) = state_grid().axis(k).lo();
    hi_(k) = state_grid().axis(k).hi();
    ulo_(k) = action_grid().axis(k).lo();
    uhi_(k) = action_grid().axis(k).hi();
  }
}

void VelocitySkill::step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const {
  check_batch(x, u);
  if (x_next.rows() != x.rows() || x_next.cols() != x.cols()) x_next.resize(x.rows(), x.cols());
  const int d = n_pos_ + n_ang_;
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    for (int k = 0; k < d; ++k) {
      const double v = x(p, k) + dt() * std::clamp(u(p, k), ulo_(k), uhi_(k));
      x_next(p, k) = k < n_pos_ ? std::clamp(v, lo_(k), hi_(k)) : wrap_angle(v);
    }
  }
}

void VelocitySkill::reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const {
  check_batch(x, u);
  if (r.size() != x.rows()) throw std::invalid_argument(name() + ": reward vector has " + std::to_string(r.size()) + " entries, expected " + std::to_string(x.rows()));
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    const auto [pos, ang] = row_errors(x, p);
    r(p) = -cost(pos, ang, u.row(p).norm());
  }
}

void VelocitySkill::goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const {
  check_rows(x, n_pos_ + n_ang_, "state");
  check_error_sizes(x, position_m, orientation_rad);
  for (Eigen::Index p = 0; p < x.rows(); ++p) std::tie(position_m(p), orientation_rad(p)) = row_errors(x, p);
}

std::pair<double, double> VelocitySkill::row_errors(const tt::PointBatch& x, Eigen::Index p) const {
  double pos2 = 0.0, ang2 = 0.0;
  for (int k = 0; k < n_pos_; ++k) pos2 += x(p, k) * x(p, k);
  for (int k = n_pos_; k < n_pos_ + n_ang_; ++k) {
    const double a = wrap_angle(x(p, k));
    ang2 += a * a;
  }
  return {std::sqrt(pos2), std::sqrt(ang2)};
}

}  // namespace lsp::skills
