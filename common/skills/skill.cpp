#include "common/skills/skill.hpp"

#include <cmath>
#include <stdexcept>


namespace lsp::skills {

double wrap_angle(double a) {
  if (a > -kPi && a <= kPi) return a;  // the common case, and remainder() is slow
  // remainder() gives [-pi, pi]; map the -pi end to +pi so the range is (-pi, pi].
  double w = std::remainder(a, 2.0 * kPi);
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

Skill::~Skill() = default;

Skill::Skill(std::string name, double dt_s, std::string dt_source, double rho) : params_(name), name_(std::move(name)) {
  const double inf = 1e300;
  params_.add("dt", dt_s, "s", std::move(dt_source), 0.0, 10.0, true, false);
  params_.add("gamma", 0.99, "1", "paper Sec. V-A (discount 0.99); REFERENCE.md TTPI defaults", 0.0, 1.0, true, true);
  params_.add("rho", rho, "1", "paper Eq. 10: 0.5 for pushing (underactuated), 1 for the other skills", 0.0, inf, false, false);
  params_.add("position_scale", 0.5, "m", "paper Eq. 11: l_p = 0.5 m (half the position box)", 0.0, inf, true, false);
  params_.add("orientation_scale", kPi, "rad", "paper Eq. 11: l_o = pi", 0.0, inf, true, false);
  params_.add("action_weight", 0.01, "1", "paper Eq. 10: weight 0.01 of c_a = ||u||", 0.0, inf, false, false);
  params_.add("success_position", 0.03, "m", "paper Sec. V-A: position error < 0.03 m", 0.0, inf, true, false);
  params_.add("success_orientation", 15.0, "deg", "paper Sec. V-A: orientation error < 15 deg", 0.0, 180.0, true, false);
}

void Skill::finish() {
  state_grid_ = params_.state_grid();
  action_grid_ = params_.action_grid();
  dt_ = params_.get("dt");
  gamma_ = params_.get("gamma");
  rho_ = params_.get("rho");
  l_p_ = params_.get("position_scale");
  l_o_ = params_.get("orientation_scale");
  w_a_ = params_.get("action_weight");
  success_pos_ = params_.get("success_position");
  success_ori_ = params_.get("success_orientation") * kPi / 180.0;
}

void Skill::success(const tt::PointBatch& x, Eigen::Ref<BoolArray> ok) const {
  if (ok.size() != x.rows())
    throw std::invalid_argument(name_ + ": success array has " + std::to_string(ok.size()) + " entries, expected " + std::to_string(x.rows()));
  Eigen::VectorXd pos(x.rows()), ori(x.rows());
  goal_errors(x, pos, ori);
  ok = pos.array() < success_pos_ && ori.array() < success_ori_;
}

void Skill::check_batch(const tt::PointBatch& x, const tt::PointBatch& u) const {
  check_rows(x, state_grid_.dims(), "state");
  check_rows(u, action_grid_.dims(), "action");
  if (x.rows() != u.rows())
    throw std::invalid_argument(name_ + ": state batch has " + std::to_string(x.rows()) + " rows but action batch has " + std::to_string(u.rows()));
}

void Skill::check_error_sizes(const tt::PointBatch& x, const Eigen::Ref<Eigen::VectorXd>& position_m,
                              const Eigen::Ref<Eigen::VectorXd>& orientation_rad) const {
  if (position_m.size() != x.rows() || orientation_rad.size() != x.rows())
    throw std::invalid_argument(name_ + ": goal error vectors have " + std::to_string(position_m.size()) + " and " +
                                std::to_string(orientation_rad.size()) + " entries, expected " + std::to_string(x.rows()));
}

void Skill::check_rows(const tt::PointBatch& x, Eigen::Index n, const char* what) const {
  if (x.cols() != n)
    throw std::invalid_argument(name_ + ": " + what + " batch has " + std::to_string(x.cols()) + " columns, expected " + std::to_string(n));
}

}  // namespace lsp::skills
