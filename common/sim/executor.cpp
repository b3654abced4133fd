#include "common/sim/executor.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "common/base/angles.hpp"
#include "common/skills/registry.hpp"

namespace lsp::sim {
namespace {

std::string range_error(const char* field, double v, const char* range) {
  return std::string(field) + ": " + std::to_string(v) + " is outside " + range;
}

// A segment has settled when its observed state moves less than this over the settle window (0.5 s),
// m or rad: a mean speed of 1 cm/s, a tenth of the skills' speed bound (0.1 m/s). A residual that
// stopped improving is not enough: a push closing in on its goal position while the box turns away
// keeps its residual level.
constexpr double kSettledMotion = 0.005;

// How long a carried body may be out of the pads before the carry counts as dropped, s: soft
// contacts flicker for a period or two as a grasp settles.
constexpr double kDropWindow = 0.2;

// Most backoffs (of the physics section's backoff each) before a transfer lifts off a face.
constexpr int kMaxBackoffs = 5;

// Distance between two skill states over the record's observed coordinates (angles wrapped).
double moved(const skills::SkillRecord& record, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d2 = 0.0;
  for (int c : record.observed_columns) {
    const bool angle = std::find(record.angle_columns.begin(), record.angle_columns.end(), c) != record.angle_columns.end();
    const double d = angle ? std::remainder(b(c) - a(c), 2.0 * kPi) : b(c) - a(c);
    d2 += d * d;
  }
  return std::sqrt(d2);
}

}  // namespace

void Perturbation::validate() const {
  if (!(friction_scale > 0 && friction_scale <= 10)) throw std::invalid_argument(range_error("friction_scale", friction_scale, "(0, 10]"));
  if (!(mass_scale > 0 && mass_scale <= 10)) throw std::invalid_argument(range_error("mass_scale", mass_scale, "(0, 10]"));
  if (!(observation_noise >= 0 && observation_noise <= 0.1))
    throw std::invalid_argument(range_error("observation_noise", observation_noise, "[0, 0.1]"));
  if (!push_force_n.allFinite() || push_force_n.norm() > 100)
    throw std::invalid_argument("push_force: |f| = " + std::to_string(push_force_n.norm()) + " N is outside [0, 100] N");
  if (!std::isfinite(push_start_s) || push_start_s > 1e4) throw std::invalid_argument(range_error("push_start", push_start_s, "[-1, 1e4] s"));
  if (!(push_duration_s >= 0 && push_duration_s <= 60)) throw std::invalid_argument(range_error("push_duration", push_duration_s, "[0, 60] s"));
}

Executor::Executor(SimWorld& world, const Perturbation& p) : world_(world), pert_(p), rng_(p.seed) {
  pert_.validate();
  if (p.friction_scale != 1.0) world_.scale_friction(p.friction_scale);
  if (p.mass_scale != 1.0) world_.scale_mass(p.mass_scale);
  const PhysicsSpec& ph = world_.spec().physics;
  substeps_ = std::max(1, static_cast<int>(std::lround(ph.control_period_s / ph.timestep_s)));
  target_ = world_.hand();
  next_sample_ = world_.time();
}

Observation Executor::truth() const {
  Observation o;
  o.object = world_.object_pose();
  o.tool = world_.tool_pose();
  o.tool6 = world_.tool_pose6();
  o.hand = world_.hand();
  return o;
}

Observation Executor::observe() {
  Observation o = truth();
  if (pert_.observation_noise > 0) {
    const double s = pert_.observation_noise;
    for (int i = 0; i < 6; ++i) o.object(i) += s * normal_(rng_);
    if (world_.spec().has_tool) {
      for (int i = 0; i < 3; ++i) o.tool(i) += s * normal_(rng_);
      o.tool6(0) = o.tool(0), o.tool6(1) = o.tool(1), o.tool6(5) = o.tool(2);
    }
  }
  return o;
}

bool Executor::advance(const HandPose& target, const Eigen::Matrix<double, 5, 1>& velocity) {
  if (!failure_.empty()) return false;
  if (stop_ && stop_()) {
    failure_ = "stopped";
    return false;
  }
  target_ = target;
  world_.command_hand(target, velocity);
  const double t = world_.time();
  const bool pushing = pert_.push_start_s >= 0 && t >= pert_.push_start_s && t < pert_.push_start_s + pert_.push_duration_s;
  world_.set_object_force(pushing ? pert_.push_force_n : Eigen::Vector3d::Zero());
  world_.step(substeps_);
  if (world_.time() + 1e-9 >= next_sample_) {
    Sample s;
    s.t = world_.time();
    s.step = step_;
    s.skill = skill_;
    s.object = world_.object_pose();
    s.hand = world_.hand().pose6();
    s.tool = world_.tool_pose();
    s.disturbed = pushing;
    samples_.push_back(std::move(s));
    next_sample_ += sample_period_s;
  }
  const std::string f = world_.fault();
  if (!f.empty()) {
    failure_ = "fault: " + f;
    return false;
  }
  return true;
}

bool Executor::grip(double opening, double wait_s) {
  world_.command_gripper(opening);
  const HandPose hold = target_;
  const double dt = world_.spec().physics.control_period_s;
  for (double t = 0; t < wait_s; t += dt)
    if (!advance(hold, Eigen::Matrix<double, 5, 1>::Zero())) return false;
  return true;
}

bool Executor::move_straight(const HandPose& to_in, double speed, double turn_rate, const std::function<double()>& floor,
                             const std::function<bool()>& halt) {
  HandPose to = to_in;
  const double dt = world_.spec().physics.control_period_s;
  const HandPose from = target_;
  const double rate = turn_rate > 0 ? turn_rate : 0.5 * world_.spec().physics.max_rate;
  const double dist = (to.position - from.position).norm();
  const double turn = std::max(std::abs(to.yaw - from.yaw), std::abs(to.pitch - from.pitch));
  const double duration = std::max(dist / speed, turn / rate);
  const int n = std::max(1, static_cast<int>(std::ceil(duration / dt)));
  Eigen::Matrix<double, 5, 1> v;
  v << (to.position - from.position) / (n * dt), (to.yaw - from.yaw) / (n * dt), (to.pitch - from.pitch) / (n * dt);
  double lowest = -1e300;
  for (int k = 1; k <= n; ++k) {
    const double a = static_cast<double>(k) / n;
    HandPose h;
    h.position = from.position + a * (to.position - from.position);
    h.yaw = from.yaw + a * (to.yaw - from.yaw);
    h.pitch = from.pitch + a * (to.pitch - from.pitch);
    if (floor) {
      // Rise (at the transfer speed) when the floor came up; the rest of the path stays above it.
      lowest = std::max(lowest, floor());
      to.position(2) = std::max(to.position(2), lowest);
      h.position(2) = std::min(std::max(h.position(2), lowest), target_.position(2) + speed * dt);
    }
    if (halt && halt()) {
      const HandPose here = world_.hand();
      return advance(here, Eigen::Matrix<double, 5, 1>::Zero());
    }
    if (!advance(h, k < n ? v : Eigen::Matrix<double, 5, 1>::Zero())) return false;
  }
  // Let the impedance catch up (bounded: a blocked hand does not hang the run).
  for (int k = 0; k < 100 && (world_.hand().position - to.position).norm() > 0.002; ++k)
    if (!advance(to, Eigen::Matrix<double, 5, 1>::Zero())) return false;
  return true;
}

bool Executor::transfer(const HandPose& target_in, double opening, bool grasp, const std::function<HandPose()>& retarget) {
  HandPose target = target_in;
  const SceneSpec& sp = world_.spec();
  const PhysicsSpec& ph = sp.physics;
  const HandPose now = world_.hand();
  target_ = now;
  ++transfers_;
  // Holding: the pads stay apart on something they touch (closed pads touching a face only push it).
  // What is held is let go before the move; closed pads are opened only once lifted clear (below),
  // since opening them on a face drives a pad into it.
  const bool closed = world_.finger_opening() < kHeldOpening;
  if (opening >= 0 && (world_.holds_object() || world_.holds_hook()) && world_.finger_opening() < opening) {
    if (!grip(ph.finger_open_m, 0.3)) return false;
  }
  // Safe height: what the hand carries (the object or the hook between its pads) clears what it does
  // not carry (the object, the hook, the table) by the clearance; never below either end of the move.
  const bool holds_object = opening < 0 && world_.holds_object();
  const bool holds_hook = opening < 0 && world_.holds_hook();
  double obstacle = sp.table_z;
  if (!holds_object) obstacle = std::max(obstacle, world_.object_z_extent()(1));
  if (sp.has_tool && !holds_hook) obstacle = std::max(obstacle, world_.hook_z_extent()(1));
  // How far the carried body reaches below the hand, as it hangs now.
  const auto safe_height = [&] {
    const double z = world_.hand().position(2);
    double below = 0.0;
    if (holds_object) below = std::max(below, z - world_.object_z_extent()(0));
    if (holds_hook) below = std::max(below, z - world_.hook_z_extent()(0));
    return std::max({now.position(2), target.position(2), obstacle + ph.clearance_m + below});
  };
  double safe = safe_height();
  HandPose up = now;
  if (closed && world_.pads_touch_object()) {
    // Back off the face first: lifting a pad pressed on it would drag the face up by friction. Until
    // the pads leave it (bounded): a pusher that pressed a box clamped against the wall sank into the
    // soft contact by more than one backoff, and the box rolled 0.9 rad up the wall as the hand rose.
    const skills::Pose6 o = world_.object_pose();
    Eigen::Vector2d away = now.position.head<2>() - o.head<2>();
    if (away.norm() > 1e-9) {
      for (int k = 0; k < kMaxBackoffs && world_.pads_touch_object(); ++k) {
        up.position.head<2>() += ph.backoff_m * away.normalized();
        if (!move_straight(up, ph.transfer_speed)) return false;
      }
    }
  }
  up.position(2) = safe;
  if (!move_straight(up, ph.transfer_speed)) return false;
  // A body held near one end (the hook by its handle) droops in the pads once the table no longer
  // carries its far end: lifted, it may hang lower than it lay. Rise until it clears (bounded).
  for (int k = 0; k < 3 && safe_height() > safe + 1e-3; ++k) {
    safe = safe_height();
    up.position(2) = safe;
    if (!move_straight(up, ph.transfer_speed)) return false;
  }
  if (opening >= 0) world_.command_gripper(opening);
  HandPose over = target;
  over.position(2) = safe;
  // A carried body can droop further on the way (it swings, the pads creep): the hand rises as it does.
  const std::function<double()> floor = holds_object || holds_hook ? std::function<double()>(safe_height) : std::function<double()>();
  if (!move_straight(over, ph.transfer_speed, -1.0, floor)) return false;
  if (retarget) {
    // Above the target, turn to the pose that puts the carried body where it must go as it hangs now.
    target = retarget();
    over = target;
    over.position(2) = std::max(target_.position(2), target.position(2));
    if (!move_straight(over, ph.transfer_speed, -1.0, floor)) return false;
  }
  if (!move_straight(target, ph.transfer_speed)) return false;
  if (grasp && !grip(0.0, 0.4)) return false;
  return true;
}

bool Executor::move_through(const std::vector<HandPose>& via, const HandPose& target, double clearance) {
  const PhysicsSpec& ph = world_.spec().physics;
  target_ = world_.hand();
  ++transfers_;
  // How far any point of the object has moved since the path was made: its centre's shift plus the
  // turn times the footprint's half-diagonal. Noise alone moves each observed coordinate by a
  // difference of two draws (sigma sqrt 2); three of those on each term are not taken for motion.
  const double half_diagonal = 0.5 * world_.spec().object_size.head<2>().norm();
  const double noise = 3.0 * std::sqrt(2.0) * pert_.observation_noise * (std::sqrt(2.0) + half_diagonal);
  bool halted = false;
  std::function<bool()> halt;
  if (clearance > 0) {
    halt = [&, seen = observe().object] {
      const skills::Pose6 o = observe().object;
      const double d = (o.head<2>() - seen.head<2>()).norm() + half_diagonal * std::abs(std::remainder(o(5) - seen(5), 2.0 * kPi));
      halted = d > clearance + noise;
      return halted;
    };
  }
  for (const HandPose& h : via) {
    if (!move_straight(h, ph.max_speed, ph.max_rate, {}, halt)) return false;
    if (halted) return true;
  }
  return move_straight(target, ph.max_speed, ph.max_rate, {}, halt);
}

SegmentResult Executor::run_segment(const skills::Skill& skill, const policy::PolicyFunction& policy, const SkillExecution& mapping,
                                    const SegmentGoal& goal, double horizon_s) {
  SegmentResult r;
  const double t0 = world_.time();
  const double dt = world_.spec().physics.control_period_s;
  const int window = std::max(1, static_cast<int>(std::lround(0.5 / dt)));  // settle window: 0.5 s
  std::deque<double> recent;
  std::deque<Eigen::VectorXd> states;
  tt::PointBatch x(1, skill.state_grid().dims()), u;
  skills::BoolArray ok(1);
  Eigen::VectorXd s;
  const skills::SkillRecord& record = skills::skill_record(skill.name());
  target_ = world_.hand();
  // Carrying, the hand's goal is the held body's goal composed with the grasp as observed: with the
  // body out of the pads it moves with the hand and is never reached (the hand circled for the whole
  // horizon). The segment ends once the body has been out of the pads for kDropWindow.
  const bool carrying = goal.held != SegmentGoal::Body::hand;
  const int drop_window = std::max(1, static_cast<int>(std::lround(kDropWindow / dt)));
  int out_of_pads = 0;
  while (true) {
    // The world may be unsound before the first step (a diverged earlier move, a bad pose set).
    if (failure_.empty() && !world_.fault().empty()) failure_ = "fault: " + world_.fault();
    if (!failure_.empty()) {
      r.end = failure_;
      break;
    }
    if (carrying) {
      const bool in_pads = goal.held == SegmentGoal::Body::object ? world_.holds_object() : world_.holds_hook();
      out_of_pads = in_pads ? 0 : out_of_pads + 1;
      if (out_of_pads >= drop_window) {
        r.end = "dropped";
        break;
      }
    }
    const Observation obs = observe();
    s = mapping.state(world_, obs, goal);
    x.row(0) = s.transpose();
    skill.success(x, ok);
    const double res = record.residual(s.transpose());
    recent.push_back(res);
    states.push_back(s);
    if (static_cast<int>(recent.size()) > window) recent.pop_front(), states.pop_front();
    if (ok(0) && (res < 1e-3 || (static_cast<int>(recent.size()) == window && recent.front() - res < 5e-4 &&
                                 moved(record, states.front(), s) < kSettledMotion))) {
      r.end = "settled";
      break;
    }
    if (world_.time() - t0 >= horizon_s) {
      r.end = "horizon";
      break;
    }
    policy(x, u);
    const Command cmd = mapping.command(world_, obs, goal, s, u.row(0).transpose(), dt, target_);
    const bool going = !cmd.transfer        ? advance(cmd.target, cmd.velocity)
                       : !cmd.via.empty() ? move_through(cmd.via, cmd.target, cmd.via_clearance)
                                          : transfer(cmd.target, cmd.opening, cmd.grasp);
    if (!going) {
      r.end = failure_;
      break;
    }
  }
  // Report the true final state, not the noisy observation.
  const Eigen::VectorXd final_state = mapping.state(world_, truth(), goal);
  x.row(0) = final_state.transpose();
  skill.success(x, ok);
  r.success = ok(0) && failure_.empty();
  r.residual = record.residual(final_state.transpose());
  r.duration_s = world_.time() - t0;
  return r;
}

}  // namespace lsp::sim
