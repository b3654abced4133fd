#pragma once
// PushSkill: quasi-static pusher-slider with an ellipsoidal limit surface (Lynch & Mason; Hogan &
// Rodriguez) and face switching: a point pusher on one of the four faces of a rectangular slider on a
// table, regulating the slider pose to the origin.
//
// State (x, y, theta, gap, p_y, f_c): slider pose in the skill frame (m, m, rad); the pusher in the
// frame of face f_c (x axis = inward push direction, origin = slider centre): gap >= 0 is its distance
// from the face along the normal, so p_x = -(h_f + r_p + gap), and p_y its position along the face.
// This is the paper's (x, y, theta, p_x, p_y, f_c) with p_x replaced by the gap: for a rectangle the
// contact value of p_x differs between faces (h_f = half the slider extent along the push direction),
// whereas the gap has the same box [0, gap_max] for every face, which a product grid needs.
// Action (v_n, v_t, f_n): pusher velocity in the face frame (m/s, v_n >= 0) and the face to push next.
//
// Faces: face f's frame is the slider frame rotated by f*pi/2, so f = 0 pushes the -x face towards +x,
// 1 the -y face towards +y, 2 the +x face towards -x, 3 the +y face towards -y.
// One step (explicit Euler, dt):
//  - f_n != f_c: the pusher moves to face f_n (same gap and p_y, p_y clipped to that face) and the step
//    continues on that face as below. As in the TTPI reference pushing model, where the next state's
//    face is the action's. Why not a step of its own: measured (quick profile, exact greedy policy), a
//    switch that costs a whole motionless step makes V depend on f_c far more (V rank 100 vs 70 at
//    iteration 19) and validation success 0.78 vs 0.94.
// Reward: the paper's Eq. 10 (pose and action costs, w_f c_f for a switch) plus, for a switch, the
// path a real pusher takes: round the slider, switch_travel(...) m at face_switch_speed v, i.e.
// n = travel / (v dt) steps. The reward charges that motion as Eq. 10's action term charges any
// pusher motion, w_a v per step, discounted over the n steps: w_a v (1 - gamma^n) / (1 - gamma)
// (about 0.07 for a neighbouring face, 0.11 for the opposite one, beside w_f = 0.1). Without it (the
// paper's model) the optimal way to turn the slider in place is a couple: opposite faces in turn, a
// switch every step, each of which takes a real pusher about 1.5 s. Why not also the time the slider
// stands still meanwhile (n steps of the state's pose cost): the quick profile's V is "22 steps, then
// rest", within which no switch earns that back; the policy stopped switching and mostly failed
// (docs/decisions/execution.md).
//  - gap > contact_tolerance (separated): the slider stays still, the pusher moves: gap -= v_n dt,
//    p_y += v_t dt.
//  - in contact: sticking / sliding up / sliding down by the motion cone (pusher_slider_motion), the
//    slider twist rotated into the world by R(theta + f pi/2), p_y += pdot_y dt, gap = 0.
// The ground friction coefficient does not appear: with a uniform pressure distribution it scales the
// limit surface as a whole and cancels out of the quasi-static kinematics.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"

namespace lsp::skills {

/// Limit-surface constant c = m_max / f_max of a uniformly pressed rectangle of side lengths
/// length x width (m), i.e. the mean distance of its points from the centre. With half-sides a, b and
/// d = sqrt(a^2 + b^2):  c = [2 a b d + a^3 ln((b + d)/a) + b^3 ln((a + d)/b)] / (6 a b).
/// A square of side s gives c = s (sqrt 2 + ln(1 + sqrt 2)) / 6 = 0.38260 s.
double limit_surface_c(double length_m, double width_m);

enum class ContactMode { separated, sticking, sliding_up, sliding_down };

/// Slider motion while the pusher touches a face, everything in that face's frame.
struct PushMotion {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< slider centre velocity, m/s
  double omega = 0.0;                           ///< slider angular velocity, rad/s
  double pdot_y = 0.0;                          ///< pusher sliding rate along the face, m/s
  ContactMode mode = ContactMode::sticking;
};

/// Motion cone edges gamma_t (top) and gamma_b (bottom) for the contact point (p_x, p_y) (m).
double motion_cone_top(double c, double mu_p, double p_x, double p_y);
double motion_cone_bottom(double c, double mu_p, double p_x, double p_y);

/// Quasi-static slider motion for pusher velocity (v_n, v_t) at contact point (p_x, p_y), limit-surface
/// constant c and pusher-slider friction mu_p. D = c^2 + p_x^2 + p_y^2, Q = [[c^2 + p_x^2, p_x p_y],
/// [p_x p_y, c^2 + p_y^2]] / D. Sticking (gamma_b v_n <= v_t <= gamma_t v_n): v = Q (v_n, v_t),
/// omega = (-p_y v_n + p_x v_t) / D, pdot_y = 0. Sliding up / down: the same with v_t replaced by
/// gamma v_n on the violated edge, pdot_y = v_t - gamma v_n.
PushMotion pusher_slider_motion(double c, double mu_p, double p_x, double p_y, double v_n, double v_t);

class PushSkill final : public Skill {
 public:
  /// State and action columns.
  enum StateCol { kX = 0, kY, kTheta, kGap, kPy, kFace };
  enum ActionCol { kVn = 0, kVt, kNextFace };

  explicit PushSkill(const nlohmann::json& overrides = {});

  void step(const tt::PointBatch& x, const tt::PointBatch& u, tt::PointBatch& x_next) const override;
  void reward(const tt::PointBatch& x, const tt::PointBatch& u, Eigen::Ref<Eigen::VectorXd> r) const override;
  void goal_errors(const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> position_m, Eigen::Ref<Eigen::VectorXd> orientation_rad) const override;

  /// Limit-surface constant of this slider, m.
  double c() const { return c_; }
  double mu_p() const { return mu_p_; }
  /// Half the slider extent along face f's push direction / along face f, m.
  double half_depth(int f) const { return (f % 2 == 0) ? 0.5 * length_ : 0.5 * width_; }
  double half_width(int f) const { return (f % 2 == 0) ? 0.5 * width_ : 0.5 * length_; }
  /// p_x of the pusher centre when it touches face f (gap 0), m (negative).
  double contact_p_x(int f) const { return -(half_depth(f) + pusher_radius_); }
  double contact_tolerance() const { return contact_tol_; }
  /// Path of a pusher going from face `from` to face `to` round the slider, m: out from its gap to the
  /// rectangle face_switch_clearance outside the faces, along it the shorter way to p_y on the new
  /// face (clipped to it), and in again to the same gap. 0 when from == to.
  double switch_travel(int from, int to, double p_y, double gap) const;
  /// Steps a face switch takes: switch_travel / (face_switch_speed dt).
  double switch_steps(int from, int to, double p_y, double gap) const;
  /// Contact mode the given state/action row would step in (for tests and diagnostics).
  ContactMode mode(const Eigen::Ref<const Eigen::RowVectorXd>& x, const Eigen::Ref<const Eigen::RowVectorXd>& u) const;

 private:
  double length_ = 0.12, width_ = 0.12, pusher_radius_ = 0.005, mu_p_ = 0.3, contact_tol_ = 1e-3;
  double w_face_ = 0.1, switch_speed_ = 0.25, switch_clearance_ = 0.02;
  double c_ = 0.0;
  Eigen::Matrix<double, 6, 2> box_;  // state box (lo, hi) per column
  Eigen::Matrix<double, 2, 2> vbox_; // (v_n, v_t) box
};

}  // namespace lsp::skills
