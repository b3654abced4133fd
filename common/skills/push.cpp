#include "common/skills/push.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lsp::skills {
namespace {

const char* kTtpiPush = "TTPI reference pushing example (Shetty, Xue, Calinon, ICLR 2024)";

int face_index(double f) { return std::clamp(static_cast<int>(std::lround(f)), 0, 3); }

}  // namespace

double limit_surface_c(double length_m, double width_m) {
  if (!(length_m > 0) || !(width_m > 0) || !std::isfinite(length_m) || !std::isfinite(width_m))
    throw std::invalid_argument("limit_surface_c: slider sides must be finite and > 0");
  const double a = 0.5 * length_m, b = 0.5 * width_m, d = std::hypot(a, b);
  return (2.0 * a * b * d + a * a * a * std::log((b + d) / a) + b * b * b * std::log((a + d) / b)) / (6.0 * a * b);
}

double motion_cone_top(double c, double mu, double px, double py) {
  return (mu * c * c - px * py + mu * px * px) / (c * c + py * py - mu * px * py);
}

double motion_cone_bottom(double c, double mu, double px, double py) {
  return (-mu * c * c - px * py - mu * px * px) / (c * c + py * py + mu * px * py);
}

PushMotion pusher_slider_motion(double c, double mu, double px, double py, double vn, double vt) {
  const double c2 = c * c;
  const double D = c2 + px * px + py * py;
  const double gt = motion_cone_top(c, mu, px, py);
  const double gb = motion_cone_bottom(c, mu, px, py);
  PushMotion m;
  double vt_eff = vt;  // tangential pusher velocity the slider's contact point follows
  if (vt > gt * vn) {
    m.mode = ContactMode::sliding_up;
    vt_eff = gt * vn;
  } else if (vt < gb * vn) {
    m.mode = ContactMode::sliding_down;
    vt_eff = gb * vn;
  } else {
    m.mode = ContactMode::sticking;
  }
  m.v.x() = ((c2 + px * px) * vn + px * py * vt_eff) / D;
  m.v.y() = (px * py * vn + (c2 + py * py) * vt_eff) / D;
  m.omega = (-py * vn + px * vt_eff) / D;
  m.pdot_y = vt - vt_eff;
  return m;
}

PushSkill::PushSkill(const nlohmann::json& o) : Skill("push", 0.025, kTtpiPush + std::string(": dt = 0.025 s"), 0.5) {
  const double inf = 1e300;
  params_.add("slider_length", 0.12, "m", "REFERENCE.md / Hogan & Rodriguez: square slider 0.12 m; extent along the slider x axis (faces 0, 2 push along it)", 0.0, 2.0, true, false);
  params_.add("slider_width", 0.12, "m", "REFERENCE.md / Hogan & Rodriguez: square slider 0.12 m; extent along the slider y axis", 0.0, 2.0, true, false);
  params_.add("pusher_radius", 0.005, "m", "REFERENCE.md / Hogan & Rodriguez: pusher radius 0.005 m", 0.0, 0.5, false, false);
  params_.add("mu_pusher", 0.3, "1", "REFERENCE.md / Hogan & Rodriguez: pusher-slider friction 0.3", 0.0, 10.0, false, false);
  params_.add("contact_tolerance", 1e-3, "m", "LSP choice: gap below which the pusher counts as touching (a step moves it <= v_n dt)", 0.0, 0.1, true, false);
  params_.add("gap_max", 0.035, "m", std::string(kTtpiPush) + ": p_x in [-0.1, -0.065] m, i.e. gap up to 0.035 m", 0.0, 1.0, true, false);
  params_.add("face_switch_weight", 0.1, "1", "paper Eq. 10: weight 0.1 of c_f = 1 - delta(f_c - f_n)", 0.0, inf, false, false);
  params_.add("face_switch_speed", 0.25, "m/s",
              "LSP choice: the speed a pusher goes round the slider at to switch faces (the MuJoCo hand's max_speed, models/domains/*/geometry.json); the larger, the nearer the paper's free switch",
              0.0, inf, true, true);
  params_.add("face_switch_clearance", 0.02, "m",
              "LSP choice: how far outside the faces the pusher's centre goes round the slider (the MuJoCo pads' footprint, 0.011 m, plus 0.01 m)", 0.0, 1.0, false,
              false);

  const char* pos_src = "paper Sec. V-A: positions in [-0.5, 0.5] m; nodes: LSP default (odd, so 0 is a node)";
  params_.add_state_axis(AxisSpec::continuous("x", "m", pos_src, -0.5, 0.5, 101));
  params_.add_state_axis(AxisSpec::continuous("y", "m", pos_src, -0.5, 0.5, 101));
  params_.add_state_axis(AxisSpec::continuous("theta", "rad", "paper Sec. V-A: orientations in [-pi, pi] (periodic, bounds fixed)", -kPi, kPi, 101, true));
  params_.add_state_axis(AxisSpec::continuous("gap", "m", "[0, gap_max] (bounds follow from gap_max)", 0.0, 0.035, 11, true));
  params_.add_state_axis(AxisSpec::continuous("p_y", "m", "[-h, h], h = max(slider_length, slider_width)/2 (bounds follow from the slider)", -0.06, 0.06, 41, true));
  params_.add_state_axis(AxisSpec::categorical_axis("f_c", "face index", "paper Sec. V-A: f_c in {0, 1, 2, 3}", {0, 1, 2, 3}));
  params_.add_action_axis(AxisSpec::continuous("v_n", "m/s", std::string(kTtpiPush) + ": v_n in [0, 0.1] m/s (REFERENCE.md: 0.05-0.1)", 0.0, 0.1, 26, false, 0.0, 10.0));
  params_.add_action_axis(AxisSpec::continuous("v_t", "m/s", std::string(kTtpiPush) + ": v_t in [-0.1, 0.1] m/s", -0.1, 0.1, 51, false, -10.0, 10.0));
  params_.add_action_axis(AxisSpec::categorical_axis("f_n", "face index", "paper Sec. V-A: f_n in {0, 1, 2, 3}", {0, 1, 2, 3}));

  params_.apply_scalars(o);
  length_ = params_.get("slider_length");
  width_ = params_.get("slider_width");
  pusher_radius_ = params_.get("pusher_radius");
  mu_p_ = params_.get("mu_pusher");
  contact_tol_ = params_.get("contact_tolerance");
  w_face_ = params_.get("face_switch_weight");
  switch_speed_ = params_.get("face_switch_speed");
  switch_clearance_ = params_.get("face_switch_clearance");
  const double h = 0.5 * std::max(length_, width_);
  params_.state_axis("p_y").lo = -h;
  params_.state_axis("p_y").hi = h;
  params_.state_axis("gap").hi = params_.get("gap_max");
  params_.apply_axes(o);
  finish();

  c_ = limit_surface_c(length_, width_);
  for (int k = 0; k < 6; ++k) {
    box_(k, 0) = state_grid().axis(k).lo();
    box_(k, 1) = state_grid().axis(k).hi();
  }
  for (int k = 0; k < 2; ++k) {
    vbox_(k, 0) = action_grid().axis(k).lo();
    vbox_(k, 1) = action_grid().axis(k).hi();
  }
}

double PushSkill::switch_travel(int from, int to, double p_y, double gap) const {
  from = std::clamp(from, 0, 3), to = std::clamp(to, 0, 3);
  if (from == to) return 0.0;
  // The rectangle's sides in loop order 0 -> 1 -> 2 -> 3 -> 0: along side f its face's p_y falls from
  // +h_t(f) to -h_t(f) (face f's tangent is the slider frame's y axis turned by f pi/2), and side f ends
  // where side f + 1 begins.
  const auto h_t = [&](int f) { return half_width(f) + switch_clearance_; };
  const auto loop = [&](int f, double p) {
    double s = 0.0;
    for (int k = 0; k < f; ++k) s += 2.0 * h_t(k);
    return s + h_t(f) - p;
  };
  const double perimeter = 2.0 * (h_t(0) + h_t(1)) * 2.0;
  const double p_from = std::clamp(p_y, -half_width(from), half_width(from)), p_to = std::clamp(p_y, -half_width(to), half_width(to));
  const double d = std::abs(loop(to, p_to) - loop(from, p_from));
  const double leg = std::abs(switch_clearance_ - pusher_radius_ - gap);
  return 2.0 * leg + std::min(d, perimeter - d);
}

double PushSkill::switch_steps(int from, int to, double p_y, double gap) const {
  return switch_travel(from, to, p_y, gap) / (switch_speed_ * dt());
}

ContactMode PushSkill::mode(const Eigen::Ref<const Eigen::RowVectorXd>& x, const Eigen::Ref<const Eigen::RowVectorXd>& u) const {
  const int f = face_index(u(kNextFace));  // the face the step pushes (see step)
  if (x(kGap) > contact_tol_) return ContactMode::separated;
  const double vn = std::clamp(u(kVn), vbox_(0, 0), vbox_(0, 1));
  const double vt = std::clamp(u(kVt), vbox_(1, 0), vbox_(1, 1));
  const double py = std::clamp(x(kPy), -half_width(f), half_width(f));
  return pusher_slider_motion(c_, mu_p_, contact_p_x(f), py, vn, vt).mode;
}

void PushSkill::step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const {
  check_batch(x, u);
  if (x_next.rows() != x.rows() || x_next.cols() != x.cols()) x_next.resize(x.rows(), x.cols());
  const double h = dt();
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    // Read the whole row first: x_next may alias x.
    double px_ = x(p, kX), py_ = x(p, kY), th = x(p, kTheta), gap = x(p, kGap), sy = x(p, kPy);
    // A face switch relocates the pusher (same gap and p_y) and pushes on the new face in the same step.
    const int f = face_index(u(p, kNextFace));
    const double vn = std::clamp(u(p, kVn), vbox_(0, 0), vbox_(0, 1));
    const double vt = std::clamp(u(p, kVt), vbox_(1, 0), vbox_(1, 1));
    if (gap > contact_tol_) {
      gap -= vn * h;
      sy += vt * h;
    } else {
      const double w = half_width(f);
      sy = std::clamp(sy, -w, w);
      const PushMotion m = pusher_slider_motion(c_, mu_p_, contact_p_x(f), sy, vn, vt);
      const double phi = th + f * (0.5 * kPi);  // face frame -> world
      const double cs = std::cos(phi), sn = std::sin(phi);
      px_ += h * (cs * m.v.x() - sn * m.v.y());
      py_ += h * (sn * m.v.x() + cs * m.v.y());
      th += h * m.omega;
      sy += h * m.pdot_y;
      gap = 0.0;
    }
    const double w = std::min(half_width(f), box_(kPy, 1));
    x_next(p, kX) = std::clamp(px_, box_(kX, 0), box_(kX, 1));
    x_next(p, kY) = std::clamp(py_, box_(kY, 0), box_(kY, 1));
    x_next(p, kTheta) = std::clamp(wrap_angle(th), box_(kTheta, 0), box_(kTheta, 1));
    x_next(p, kGap) = std::clamp(gap, box_(kGap, 0), box_(kGap, 1));
    x_next(p, kPy) = std::clamp(sy, -w, w);
    x_next(p, kFace) = f;
  }
}

void PushSkill::reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const {
  check_batch(x, u);
  if (r.size() != x.rows()) throw std::invalid_argument("push: reward vector has " + std::to_string(r.size()) + " entries, expected " + std::to_string(x.rows()));
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    const double pos = std::sqrt(x(p, kX) * x(p, kX) + x(p, kY) * x(p, kY));
    const double ori = std::abs(wrap_angle(x(p, kTheta)));
    const double act = std::sqrt(u(p, kVn) * u(p, kVn) + u(p, kVt) * u(p, kVt));
    const int fc = face_index(x(p, kFace)), fn = face_index(u(p, kNextFace));
    double sw = 0.0;
    if (fc != fn) {
      const double n = switch_steps(fc, fn, x(p, kPy), std::max(0.0, x(p, kGap)));
      const double still = 1.0 - gamma() < 1e-12 ? n : (1.0 - std::pow(gamma(), n)) / (1.0 - gamma());
      sw = w_face_ + cost(0.0, 0.0, switch_speed_) * still;
    }
    r(p) = -(cost(pos, ori, act) + sw);
  }
}

void PushSkill::goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const {
  check_rows(x, 6, "state");
  check_error_sizes(x, position_m, orientation_rad);
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    position_m(p) = std::sqrt(x(p, kX) * x(p, kX) + x(p, kY) * x(p, kY));
    orientation_rad(p) = std::abs(wrap_angle(x(p, kTheta)));
  }
}

}  // namespace lsp::skills
