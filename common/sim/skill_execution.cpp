#include "common/sim/skill_execution.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "common/base/angles.hpp"
#include "common/base/text.hpp"
#include "common/skills/registry.hpp"
#include "common/skills/skill.hpp"

namespace lsp::sim {
namespace {

// World half extents of the object box at orientation (roll, pitch, yaw).
Eigen::Vector3d half_extents(const SimWorld& w, const skills::Pose6& p) {
  return 0.5 * (skills::rotation_rpy(p(3), p(4), p(5)).cwiseAbs() * w.spec().object_size);
}

// The planar pose of the segment's body: the hook's, or the object's heading on the face it lies on.
Eigen::Vector3d planar_of(const Observation& o, const SegmentGoal& g) {
  if (g.body == SegmentGoal::Body::tool) return o.tool;
  return {o.object(0), o.object(1), skills::heading_on_rest(o.object, g.rest(0), g.rest(1))};
}

// The object resting flat at the table's centre, yaw 0: where a trial's goal puts it.
skills::Pose6 centre_rest(const SimWorld& w) {
  const SceneSpec& sp = w.spec();
  skills::Pose6 p;
  p << 0.5 * (sp.table_x_lo + sp.table_x_hi), 0.5 * (sp.table_y_lo + sp.table_y_hi), sp.table_z + 0.5 * sp.object_size(2), 0.0, 0.0, 0.0;
  return p;
}

// A planar trial start: the goal at the table's centre, the object placed at planar state s(0..2)
// in that goal's frame, resting flat. Returns the object's pose.
skills::Pose6 stage_planar(SimWorld& w, const Eigen::VectorXd& s, SegmentGoal& goal) {
  skills::Pose6 o = centre_rest(w);
  goal.planar << o(0), o(1), o(5);
  const Eigen::Vector3d B = skills::se2_from_frame(s.head<3>(), goal.planar);
  o(0) = B(0), o(1) = B(1), o(5) = B(2);
  w.set_object_pose(o);
  return o;
}

// Width of the object box across world direction phi (horizontal), m.
double width_across(const SimWorld& w, const skills::Pose6& p, double phi) {
  const Eigen::Vector3d d = skills::rotation_rpy(p(3), p(4), p(5)).transpose() * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
  return d.cwiseAbs().dot(w.spec().object_size);
}

// A hand yaw whose closing axis (hand y = (-sin yaw, cos yaw)) is parallel to direction phi, nearest
// `ref` (the pads are symmetric: phi - pi/2 and phi + pi/2 both do).
double closing_yaw(double phi, double ref) {
  const double a = unwrap_near(phi - kHalfPi, ref), b = unwrap_near(phi + kHalfPi, ref);
  return std::abs(a - ref) <= std::abs(b - ref) ? a : b;
}

// Grasp from the top for dragging (pull) and pivoting: the pads reach from the top face down to their
// full length, closing along `closing_dir` (world angle). The top face is where it is with the object
// resting on the table, not where it is observed: the pads hold the object, so a grasp height that
// followed an observed height a few mm too high lifted it, which raised the observation and the grasp
// again (under observation noise a pull carried its object 0.4 m up).
HandPose top_grasp(const SimWorld& w, const skills::Pose6& obj, double closing_dir, const HandPose& near) {
  const Eigen::Vector3d ext = half_extents(w, obj);
  HandPose h;
  h.position << obj(0), obj(1), w.spec().table_z + 2.0 * ext(2) - pad_half_size(w.spec())(2);
  h.yaw = closing_yaw(closing_dir, near.yaw);
  h.pitch = 0.0;
  return h;
}

class PusherFaceExecution final : public SkillExecution {
  // How far the closed pads' footprint keeps off the object on the way round it, m.
  static constexpr double kAroundClearance = 0.01;

 public:
  Eigen::VectorXd state(const SimWorld& w, const Observation& o, const SegmentGoal& g) const override {
    const Eigen::Vector3d B = planar_of(o, g);
    Eigen::VectorXd s(6);
    s.head<3>() = skills::se2_in_frame(B, g.planar);
    const Contact c = contact_of(w, o, B);
    s(3) = c.gap, s(4) = c.p_y, s(5) = c.face;
    return s;
  }

  Command command(const SimWorld& w, const Observation& o, const SegmentGoal& g, const Eigen::VectorXd& s, const Eigen::VectorXd& u,
                  double dt, const HandPose& target) const override {
    const Eigen::Vector3d B = planar_of(o, g);
    const int f = std::clamp(static_cast<int>(std::lround(u(2))), 0, 3);
    const double phi = B(2) + f * kHalfPi;
    const Eigen::Vector2d n(std::cos(phi), std::sin(phi)), t(-std::sin(phi), std::cos(phi));
    const Contact c = contact_of(w, o, B);
    const double hw = half_width(w, f);
    const bool at_face = c.face == f && c.gap > -0.005 && c.gap < 0.04 && std::abs(c.p_y) <= hw + 0.005 &&
                         std::abs(o.hand.position(2) - o.object(2)) < 0.015;
    Command cmd;
    if (!at_face) {
      // The model's face switch: the pusher moves to face f at the same p_y (clipped to the face) and a
      // small gap; here by a transfer around the object.
      const double py = std::clamp(s(4), -(hw - pad_half_size(w.spec())(0)), hw - pad_half_size(w.spec())(0));
      const double back = half_depth(w, f) + w.spec().pusher_radius + 0.005;
      cmd.target.position << B(0) - back * n(0) + py * t(0), B(1) - back * n(1) + py * t(1), o.object(2);
      cmd.target.yaw = closing_yaw(phi, o.hand.yaw);
      cmd.target.pitch = 0.0;
      cmd.transfer = true;
      cmd.via = around(w, o, B, c, f, py, cmd.target.yaw);
      cmd.via_clearance = kAroundClearance;
      return cmd;
    }
    const Eigen::Vector2d v = u(0) * n + u(1) * t;
    HandPose base = target;
    if ((target.position - o.hand.position).norm() > 0.02) base = o.hand;  // no wind-up when blocked
    cmd.target = base;
    cmd.target.position.head<2>() += v * dt;
    cmd.target.position(2) = o.object(2);
    cmd.target.yaw = closing_yaw(phi, o.hand.yaw);
    cmd.target.pitch = 0.0;
    cmd.velocity << v(0), v(1), 0.0, 0.0, 0.0;
    return cmd;
  }

  std::optional<Eigen::Vector2d> object_on_table(const SegmentGoal& g, const Eigen::Ref<const Eigen::RowVectorXd>& s) const override {
    return skills::se2_from_frame(s.head<3>().transpose(), g.planar).head<2>();
  }

  std::optional<Stage> stage(SimWorld& w, const Eigen::VectorXd& s, bool) const override {
    Stage st;
    const skills::Pose6 o = stage_planar(w, s, st.goal);
    const Eigen::Vector3d B(o(0), o(1), o(5));
    const int f = std::clamp(static_cast<int>(std::lround(s(5))), 0, 3);
    const double phi = B(2) + f * kHalfPi;
    const Eigen::Vector2d n(std::cos(phi), std::sin(phi)), t(-std::sin(phi), std::cos(phi));
    const double back = half_depth(w, f) + w.spec().pusher_radius + std::max(0.0, s(3));
    HandPose h;
    h.position << B(0) - back * n(0) + s(4) * t(0), B(1) - back * n(1) + s(4) * t(1), o(2);
    h.yaw = closing_yaw(phi, 0.0);
    w.set_hand(h, 0.0);
    st.fingers = 0.0;
    return st;
  }

 private:
  struct Contact {
    double gap = 0.0, p_y = 0.0;
    int face = 0;
  };
  // A face switch of a pusher that is at the object (at its mid-height, near a face): the pusher goes
  // round the object in the plane, on the rectangle `m` outside its faces (the closed pads' footprint,
  // turning at any point of it, clears the object by 1 cm), the shorter way that does not meet the
  // wall, and turns to the new face's closing yaw on the first leg. Empty (lift, move, lower instead)
  // when the hand is not at the object or both ways meet the wall. The model's face switch takes no
  // time; lifting over the object took about 3.5 s a switch, and a push's policy switches faces
  // several times (the rotation in place).
  static std::vector<HandPose> around(const SimWorld& w, const Observation& o, const Eigen::Vector3d& B, const Contact& c, int f, double py,
                                      double yaw) {
    const SceneSpec& sp = w.spec();
    const Eigen::Vector3d pad = pad_half_size(sp);
    const double reach = std::hypot(pad(0), 2.0 * pad(1));
    const double m = reach + kAroundClearance;
    const double X = 0.5 * sp.object_size(0) + m, Y = 0.5 * sp.object_size(1) + m;
    const Eigen::Vector3d r = skills::se2_in_frame(Eigen::Vector3d(o.hand.position(0), o.hand.position(1), 0.0), B);
    const bool at_object = std::abs(o.hand.position(2) - o.object(2)) < 0.015 && std::abs(r(0)) < X + 0.03 && std::abs(r(1)) < Y + 0.03 &&
                           c.gap < 0.04;
    if (!at_object || c.face == f) return {};
    // Side k of the rectangle: its fixed coordinate (face 0: x = -X, 1: y = -Y, 2: x = X, 3: y = Y).
    const auto on_side = [&](int k, Eigen::Vector2d p) {
      if (k % 2 == 0) p(0) = k == 0 ? -X : X;
      else p(1) = k == 1 ? -Y : Y;
      return p;
    };
    const auto world = [&](const Eigen::Vector2d& p, double hand_yaw) {
      const double cs = std::cos(B(2)), sn = std::sin(B(2));
      HandPose h;
      h.position << B(0) + cs * p(0) - sn * p(1), B(1) + sn * p(0) + cs * p(1), o.object(2);
      h.yaw = hand_yaw;
      return h;
    };
    // Where the pusher enters the new side: at p_y along face f.
    const double a = f * kHalfPi;
    const Eigen::Vector2d t(-std::sin(a), std::cos(a));
    const Eigen::Vector2d in = on_side(f, py * t);
    std::vector<HandPose> best;
    double best_len = 1e300;
    for (int dir : {1, -1}) {
      std::vector<Eigen::Vector2d> pts{on_side(c.face, r.head<2>())};
      for (int k = c.face; k != f; k = (k + dir + 4) % 4) pts.push_back(on_side((k + dir + 4) % 4, on_side(k, Eigen::Vector2d::Zero())));
      pts.push_back(in);
      std::vector<HandPose> via;
      double len = (pts.front() - r.head<2>()).norm();
      bool clear = true;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        via.push_back(world(pts[i], i == 0 ? o.hand.yaw : yaw));
        if (i > 0) len += (pts[i] - pts[i - 1]).norm();
        if (sp.has_wall && via.back().position(1) + reach > sp.wall_y) clear = false;
      }
      if (clear && len < best_len) best = std::move(via), best_len = len;
    }
    return best;
  }
  static double half_depth(const SimWorld& w, int f) { return 0.5 * w.spec().object_size(f % 2 == 0 ? 0 : 1); }
  static double half_width(const SimWorld& w, int f) { return 0.5 * w.spec().object_size(f % 2 == 0 ? 1 : 0); }
  // The pusher (grasp point) in the frame of the face it is most behind.
  static Contact contact_of(const SimWorld& w, const Observation& o, const Eigen::Vector3d& B) {
    const Eigen::Vector3d r = skills::se2_in_frame(Eigen::Vector3d(o.hand.position(0), o.hand.position(1), 0.0), B);
    Contact c;
    double best = -1e300;
    for (int f = 0; f < 4; ++f) {
      const double a = f * kHalfPi;
      const double behind = -(r(0) * std::cos(a) + r(1) * std::sin(a));
      if (behind > best) best = behind, c.face = f;
    }
    const double a = c.face * kHalfPi;
    const double px = r(0) * std::cos(a) + r(1) * std::sin(a);
    c.p_y = -r(0) * std::sin(a) + r(1) * std::cos(a);
    c.gap = std::max(0.0, -px - half_depth(w, c.face) - w.spec().pusher_radius);
    return c;
  }
};

class BodyTwistExecution final : public SkillExecution {
 public:
  Eigen::VectorXd state(const SimWorld&, const Observation& o, const SegmentGoal& g) const override {
    return skills::se2_in_frame(planar_of(o, g), g.planar);
  }

  Command command(const SimWorld& w, const Observation& o, const SegmentGoal& g, const Eigen::VectorXd&, const Eigen::VectorXd& u,
                  double dt, const HandPose& target) const override {
    const Eigen::Vector3d B = planar_of(o, g);
    if (g.body == SegmentGoal::Body::object && !w.holds_object()) {
      Command regrasp;
      regrasp.target = contact(w, o, g);
      regrasp.transfer = true;
      regrasp.opening = gripper_opening(w);
      regrasp.grasp = true;
      return regrasp;
    }
    const double c = std::cos(g.planar(2)), s = std::sin(g.planar(2));
    const Eigen::Vector2d v(c * u(0) - s * u(1), s * u(0) + c * u(1));
    const double omega = u(2);
    // The body's twist at the grasp point.
    const Eigen::Vector2d r = o.hand.position.head<2>() - B.head<2>();
    const Eigen::Vector2d vh = v + omega * Eigen::Vector2d(-r(1), r(0));
    HandPose base = target;
    if ((target.position - o.hand.position).norm() > 0.02) base = o.hand;
    Command cmd;
    cmd.target = base;
    cmd.target.position.head<2>() += vh * dt;
    cmd.target.yaw += omega * dt;
    cmd.velocity << vh(0), vh(1), 0.0, omega, 0.0;
    if (g.body == SegmentGoal::Body::object) {
      const HandPose grasp = top_grasp(w, o.object, B(2) + kHalfPi, o.hand);
      cmd.target.position(2) = grasp.position(2);
    }
    return cmd;
  }
  bool needs_contact() const override { return true; }
  HandPose contact(const SimWorld& w, const Observation& o, const SegmentGoal& g) const override {
    if (g.body != SegmentGoal::Body::object) return o.hand;  // the hook is already held
    // Grip across the object's narrower horizontal extent (its heading is along one face normal),
    // unless that puts a pad between the object and the wall at the goal: pinched there, it holds
    // the object off the wall and drags it up when the hand lets go and lifts.
    const double h = planar_of(o, g)(2);
    double first = h, second = h + kHalfPi;
    if (width_across(w, o.object, second) < width_across(w, o.object, first)) std::swap(first, second);
    return top_grasp(w, o.object, pad_at_wall(w, o, g, first - h) && !pad_at_wall(w, o, g, second - h) ? second : first, o.hand);
  }
  double gripper_opening(const SimWorld& w) const override { return w.spec().physics.finger_open_m; }

  std::optional<Stage> stage(SimWorld& w, const Eigen::VectorXd& s, bool) const override {
    Stage st;
    const skills::Pose6 o = stage_planar(w, s, st.goal);
    Observation obs;
    obs.object = o;
    const HandPose h = contact(w, obs, st.goal);
    // The pads on the faces across the closing axis, then squeezing.
    const double phi = std::atan2(std::cos(h.yaw), -std::sin(h.yaw));
    w.set_hand(h, 0.5 * width_across(w, o, phi));
    st.fingers = 0.0;
    return st;
  }

 private:
  // Whether, closing at `rel` to the object's heading, the outer face of a closed pad would be past
  // the wall when the object is at the segment's goal.
  static bool pad_at_wall(const SimWorld& w, const Observation& o, const SegmentGoal& g, double rel) {
    if (!w.spec().has_wall) return false;
    const double half = 0.5 * width_across(w, o.object, planar_of(o, g)(2) + rel) + 2.0 * pad_half_size(w.spec())(1);
    return g.planar(1) + std::abs(std::sin(g.planar(2) + rel)) * half > w.spec().wall_y;
  }
};

class WallPivotExecution final : public SkillExecution {
 public:
  Eigen::VectorXd state(const SimWorld&, const Observation& o, const SegmentGoal& g) const override {
    Eigen::VectorXd s(2);
    s << skills::rotation_about_x(g.pivot_start, o.object), g.beta_goal;
    return s;
  }

  Command command(const SimWorld& w, const Observation& o, const SegmentGoal& g, const Eigen::VectorXd& s, const Eigen::VectorXd& u,
                  double dt, const HandPose& target) const override {
    // The commanded angle integrates the policy's rate (the hand started the segment at pitch 0, so the
    // last target's |pitch| is the last commanded beta); it is re-anchored to the observed angle only
    // when the box has slipped far from it, so that a little slip in the grasp does not unwind it.
    double last = std::abs(target.pitch);
    if (std::abs(last - s(0)) > 0.15) last = s(0);
    const double beta = std::clamp(last + u(0) * dt, 0.0, kHalfPi);
    Command cmd;
    cmd.target = hand_at(w, g, beta, o.hand);
    const HandPose now = hand_at(w, g, std::clamp(last, 0.0, kHalfPi), o.hand);
    cmd.velocity.head<3>() = (cmd.target.position - now.position) / dt;
    cmd.velocity(3) = (cmd.target.yaw - now.yaw) / dt;
    cmd.velocity(4) = (cmd.target.pitch - now.pitch) / dt;
    return cmd;
  }
  bool needs_contact() const override { return true; }
  HandPose contact(const SimWorld& w, const Observation& o, const SegmentGoal& g) const override { return hand_at(w, g, 0.0, o.hand); }
  double gripper_opening(const SimWorld& w) const override { return w.spec().physics.finger_open_m; }

  std::optional<Stage> stage(SimWorld& w, const Eigen::VectorXd& s, bool) const override {
    if (!w.spec().has_wall) return std::nullopt;
    Stage st;
    skills::Pose6 start = centre_rest(w);
    start(1) = w.spec().wall_y - 0.5 * w.spec().object_size(1);
    st.goal.pivot_start = start;
    st.goal.beta_goal = s(1);
    // The box at angle beta of the model's kinematics, held by its faces normal to world x.
    const double beta = std::clamp(s(0), 0.0, kHalfPi);
    const Eigen::Vector3d ext = half_extents(w, start);
    const double l1 = ext(1), l2 = ext(2), cb = std::cos(beta), sb = std::sin(beta);
    skills::Pose6 o = start;
    o.head<3>() << start(0), w.spec().wall_y - (l1 * cb + l2 * sb), w.spec().table_z + l1 * sb + l2 * cb;
    o.tail<3>() = skills::rpy_of(skills::rotation_rpy(beta, 0.0, 0.0) * skills::rotation_rpy(start(3), start(4), start(5)));
    w.set_object_pose(o);
    w.set_hand(hand_at(w, st.goal, beta, HandPose{}), 0.5 * w.spec().object_size(0));
    st.fingers = 0.0;
    return st;
  }

 private:
  // The hand holding the box at its top by the faces normal to world x, the box at angle beta of the
  // model's kinematics: centre (wall distance, height) = pivot_box_centre(beta, l1, l2) from the
  // wall-floor corner (the box's wall-side face when it started), orientation Rx(beta) R_start.
  static HandPose hand_at(const SimWorld& w, const SegmentGoal& g, double beta, const HandPose& near) {
    const Eigen::Vector3d ext = half_extents(w, g.pivot_start);
    const double l1 = ext(1), l2 = ext(2);
    const double cb = std::cos(beta), sb = std::sin(beta);
    // The path starts where the box is: a push that stopped short of the wall (inside its 0.03 m
    // success test) leaves the box's face a little off it, and the hand, holding the box, moves it
    // along the same path shifted by that gap rather than grasping it off centre.
    const double wall = std::min(w.spec().wall_y, g.pivot_start(1) + l1);
    const Eigen::Vector3d centre(g.pivot_start(0), wall - (l1 * cb + l2 * sb), w.spec().table_z + l1 * sb + l2 * cb);
    const Eigen::Matrix3d Rx = skills::rotation_rpy(beta, 0.0, 0.0);
    const Eigen::Vector3d grip = centre + Rx * Eigen::Vector3d(0.0, 0.0, l2 - pad_half_size(w.spec())(2));
    const Eigen::Matrix3d R = Rx * skills::rotation_rpy(0.0, 0.0, closing_yaw(0.0, near.yaw));
    return hand_pose_from(grip, R, near);
  }
};

// The roll-pitch-yaw triple of R nearest roll 0. R has two, (r, p, y) with |p| <= pi/2 (rpy_of) and
// (r + pi, pi - p, y + pi); at |p| = pi/2 only y -+ r is defined (Rz(y) Ry(+-pi/2) Rx(r) =
// Rz(y -+ r) Ry(+-pi/2)): the roll goes into the yaw.
Eigen::Vector3d rpy_low_roll(const Eigen::Matrix3d& R) {
  Eigen::Vector3d a = skills::rpy_of(R);
  const Eigen::Vector3d b(skills::wrap_angle(a(0) + kPi), skills::wrap_angle((a(1) >= 0 ? kPi : -kPi) - a(1)), skills::wrap_angle(a(2) + kPi));
  if (std::abs(b(0)) < std::abs(a(0))) a = b;
  if (std::abs(std::cos(a(1))) < 1e-9) {
    a(2) = skills::wrap_angle(a(2) - (a(1) > 0 ? 1.0 : -1.0) * a(0));
    a(0) = 0.0;
  }
  return a;
}

// The hand pose in the goal frame. In a goal frame whose z axis is (nearly) vertical, a top grasp or
// placement, the hand's poses (no roll joint: Rz(yaw) Ry(pitch)) are the roll-free triples Rz(y) Ry(p),
// p anywhere in (-pi, pi]; rpy_of's triple of a hand pitched beyond pi/2 has its roll near pi instead,
// which asks the policy for a half turn of roll the hand cannot make (it stalled there). So there
// the triple nearest roll 0 (rpy_low_roll). Elsewhere (a side grasp: the goal's z axis horizontal)
// a roll in the goal frame is a turn the hand can make, and rpy_of's triple is kept.
skills::Pose6 hand_in_goal(const skills::Pose6& hand, const skills::Pose6& goal) {
  skills::Pose6 rel = skills::se3_in_frame(hand, goal);
  const Eigen::Matrix3d Rg = skills::rotation_rpy(goal(3), goal(4), goal(5));
  constexpr double kVertical = 0.9;  // the goal's z axis within about 25 degrees of vertical
  if (Rg(2, 2) >= kVertical) rel.tail<3>() = rpy_low_roll(Rg.transpose() * skills::rotation_rpy(hand(3), hand(4), hand(5)));
  return rel;
}

class HandPoseExecution final : public SkillExecution {
 public:
  Eigen::VectorXd state(const SimWorld&, const Observation& o, const SegmentGoal& g) const override {
    return hand_in_goal(o.hand.pose6(), hand_goal(o, g));
  }

  Command command(const SimWorld&, const Observation& o, const SegmentGoal& g, const Eigen::VectorXd& s, const Eigen::VectorXd& u,
                  double dt, const HandPose& target) const override {
    // The velocity integrates on the last target, not on the observed pose: under a load (the body
    // held, gravity) the impedance then holds its spring force instead of stalling a step short.
    // A target far from the hand (blocked) restarts from the observed pose, so it does not wind up.
    const skills::Pose6 goal = hand_goal(o, g);
    const bool near = (target.position - o.hand.position).norm() < 0.02 && std::abs(target.yaw - o.hand.yaw) < 0.1 &&
                      std::abs(target.pitch - o.hand.pitch) < 0.1;
    const skills::Pose6 from = near ? hand_in_goal(target.pose6(), goal) : skills::Pose6(s);
    const skills::Pose6 next = skills::se3_from_frame(skills::Pose6(from + dt * u), goal);
    Command cmd;
    cmd.target = hand_pose_from(next.head<3>(), skills::rotation_rpy(next(3), next(4), next(5)), o.hand);
    const HandPose base = near ? target : o.hand;
    cmd.velocity.head<3>() = (cmd.target.position - base.position) / dt;
    cmd.velocity(3) = (cmd.target.yaw - base.yaw) / dt;
    cmd.velocity(4) = (cmd.target.pitch - base.pitch) / dt;
    return cmd;
  }

  std::optional<Stage> stage(SimWorld& w, const Eigen::VectorXd& s, bool holding) const override {
    // The goal: a top grasp of the object resting at the table's centre (pick), or that object
    // placed there, held by such a grasp (place). The hand has no roll joint: the start's roll is
    // dropped (the trial's caller rolls the analytic model out from the state as staged).
    Stage st;
    const skills::Pose6 rest = centre_rest(w);
    skills::Pose6 grasp = rest;
    grasp(2) = rest(2) + 0.5 * w.spec().object_size(2);
    st.goal.hand = grasp;
    skills::Pose6 rel = s.head<6>();
    rel(3) = 0.0;
    const skills::Pose6 hand = skills::se3_from_frame(rel, grasp);
    const HandPose h = hand_pose_from(hand.head<3>(), skills::rotation_rpy(hand(3), hand(4), hand(5)), HandPose{});
    if (holding) {
      st.goal.held = SegmentGoal::Body::object;
      st.goal.held_goal = rest;
      // The object where the grasp puts it relative to the hand.
      w.set_object_pose(skills::se3_from_frame(skills::se3_in_frame(rest, grasp), h.pose6()));
      w.set_hand(h, 0.5 * w.spec().object_size(1));
      st.fingers = 0.0;
    } else {
      w.set_object_pose(rest);
      w.set_hand(h, w.spec().physics.finger_open_m);
      st.fingers = w.spec().physics.finger_open_m;
    }
    return st;
  }
};

// One mapping per way of moving, by the name a skill record's `execution` gives.
const std::map<std::string, std::unique_ptr<SkillExecution>>& table() {
  static const auto* t = [] {
    auto* m = new std::map<std::string, std::unique_ptr<SkillExecution>>();
    (*m)["pusher_face"] = std::make_unique<PusherFaceExecution>();
    (*m)["body_twist"] = std::make_unique<BodyTwistExecution>();
    (*m)["wall_pivot"] = std::make_unique<WallPivotExecution>();
    (*m)["hand_pose"] = std::make_unique<HandPoseExecution>();
    return m;
  }();
  return *t;
}

}  // namespace

skills::Pose6 hand_goal(const Observation& o, const SegmentGoal& g) {
  if (g.held == SegmentGoal::Body::hand) return g.hand;
  const skills::Pose6& body = g.held == SegmentGoal::Body::tool ? o.tool6 : o.object;
  return skills::se3_from_frame(skills::se3_in_frame(o.hand.pose6(), body), g.held_goal);
}

const SkillExecution& skill_execution(const std::string& skill) {
  const std::string& name = skills::skill_record(skill).execution;
  const auto it = table().find(name);
  if (it == table().end())
    throw std::invalid_argument("skill '" + skill + "': execution mapping '" + name + "' is unknown; allowed: " + join(execution_mappings()));
  return *it->second;
}

std::vector<std::string> execution_mappings() {
  std::vector<std::string> out;
  for (const auto& [k, v] : table()) out.push_back(k);
  return out;
}

}  // namespace lsp::sim
