#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "common/base/angles.hpp"
#include "common/sim/executor.hpp"
#include "common/sim/skill_execution.hpp"
#include "common/sim/support_guard.hpp"
#include "common/sim/world.hpp"
#include "common/skills/registry.hpp"
#include "common/skills/push.hpp"

using namespace lsp;

namespace {


sim::SceneSpec box_scene() {
  sim::SceneSpec s;
  s.name = "test";
  s.object_size = {0.12, 0.12, 0.08};
  return s;
}

// A 0.05 m block of 0.1 kg and the hook on a 1 m x 1 m table.
sim::SceneSpec tool_scene(const std::string& name) {
  sim::SceneSpec s;
  s.name = name;
  s.object_size = {0.05, 0.05, 0.05};
  s.physics.object_mass_kg = 0.1;
  s.has_tool = true;
  s.table_x_lo = 0.1, s.table_x_hi = 1.1, s.table_y_lo = -0.5, s.table_y_hi = 0.5;
  return s;
}

// The box scene with the wall at y = 0.35.
sim::SceneSpec wall_scene() {
  sim::SceneSpec s = box_scene();
  s.has_wall = true;
  s.wall_y = 0.35;
  return s;
}

// Puts the box resting against the wall at x = 0.5 and the closed pusher on its outer face at x,
// `into` m into it; returns the box's pose and sets `hand` to the pusher's pose.
skills::Pose6 pusher_on_box_at_wall(sim::SimWorld& w, double x, double into, sim::HandPose& hand) {
  const sim::SceneSpec& s = w.spec();
  skills::Pose6 o;
  o << 0.5, s.wall_y - 0.5 * s.object_size(1), 0.5 * s.object_size(2), 0.0, 0.0, 0.0;
  w.set_object_pose(o);
  hand.position << x, o(1) - 0.5 * s.object_size(1) - s.pusher_radius + into, o(2);
  hand.yaw = 0.0;
  w.set_hand(hand, 0.0);
  return o;
}

// The highest the object's centre was in the executor's trajectory samples, m.
double highest_object(const sim::Executor& ex) {
  double highest = -1e300;
  for (const sim::Sample& q : ex.samples()) highest = std::max(highest, q.object(2));
  return highest;
}

// Puts the box resting flat at (0.5, 0) with heading `yaw`; returns its pose.
skills::Pose6 rest_box(sim::SimWorld& w, double yaw) {
  skills::Pose6 o;
  o << 0.5, 0.0, 0.5 * w.spec().object_size(2), 0.0, 0.0, yaw;
  w.set_object_pose(o);
  return o;
}

// Steps the world for `seconds` at the control period, calling `control(t)` before each period.
template <class F>
void run(sim::SimWorld& w, double seconds, F control) {
  const int sub = static_cast<int>(std::lround(w.spec().physics.control_period_s / w.spec().physics.timestep_s));
  const int periods = static_cast<int>(std::lround(seconds / w.spec().physics.control_period_s));
  for (int k = 0; k < periods; ++k) {
    control(k * w.spec().physics.control_period_s);
    w.step(sub);
  }
}

}  // namespace

TEST_CASE("the generated scene has the bodies, sizes and frictions of its spec", "[sim]") {
  sim::SceneSpec s = box_scene();
  s.has_wall = true;
  s.wall_y = 0.3;
  s.physics.friction_table_object = 0.42;
  sim::SimWorld w(s);
  const mjModel* m = w.model();
  const int g = mj_name2id(m, mjOBJ_GEOM, "object");
  REQUIRE(g >= 0);
  CHECK(m->geom_size[3 * g + 0] == Approx(0.06));
  CHECK(m->geom_size[3 * g + 1] == Approx(0.06));
  CHECK(m->geom_size[3 * g + 2] == Approx(0.04));
  const int b = mj_name2id(m, mjOBJ_BODY, "object");
  CHECK(m->body_mass[b] == Approx(s.physics.object_mass_kg));
  CHECK(mj_name2id(m, mjOBJ_GEOM, "wall") >= 0);
  CHECK(mj_name2id(m, mjOBJ_BODY, "hook") < 0);
  // Every contact is an explicit pair; the table-object pair carries the spec's coefficient.
  bool found = false;
  const int table = mj_name2id(m, mjOBJ_GEOM, "table");
  for (int i = 0; i < m->npair; ++i)
    if ((m->pair_geom1[i] == g && m->pair_geom2[i] == table) || (m->pair_geom1[i] == table && m->pair_geom2[i] == g)) {
      found = true;
      CHECK(m->pair_friction[5 * i] == Approx(0.42));
    }
  CHECK(found);
  // The object stands on its support feet (in the table pair), one grid per face.
  CHECK(mj_name2id(m, mjOBJ_GEOM, (std::string(sim::names::kObjectFoot) + std::to_string(sim::object_feet(s) - 1)).c_str()) >= 0);
  for (int i = 0; i < m->ngeom; ++i) CHECK((m->geom_contype[i] | m->geom_conaffinity[i]) == 0);
  CHECK(m->opt.timestep == Approx(s.physics.timestep_s));
}

TEST_CASE("a short push in MuJoCo moves the box as the quasi-static pusher-slider model does", "[sim]") {
  const sim::SceneSpec s = box_scene();
  sim::SimWorld w(s);
  skills::Pose6 o;
  o << 0.5, 0.0, 0.04, 0.0, 0.0, 0.0;
  w.set_object_pose(o);
  const double r = s.pusher_radius, h = 0.06, vn = 0.05, duration = 1.0;
  const double py = GENERATE(0.0, 0.025);
  // Pusher on face 0 (the -x face), touching, at p_y along the face; the closing axis (hand y) is the
  // push direction, so the closed pads present a pusher of radius r to the face.
  sim::HandPose hand;
  hand.position << o(0) - h - r, py, o(2);
  hand.yaw = -0.5 * kPi;
  w.set_hand(hand, 0.0);
  run(w, 0.2, [&](double) { w.command_hand(hand); });  // settle
  const skills::Pose6 start = w.object_pose();
  // Closed loop in the face frame as the skill model is: v = R(theta) (v_n, 0).
  sim::HandPose target = w.hand();
  run(w, duration, [&](double) {
    const double th = w.object_pose()(5);
    Eigen::Matrix<double, 5, 1> v = Eigen::Matrix<double, 5, 1>::Zero();
    v(0) = vn * std::cos(th), v(1) = vn * std::sin(th);
    target.position += v.head<3>() * s.physics.control_period_s;
    w.command_hand(target, v);
  });
  REQUIRE(w.fault().empty());
  const skills::Pose6 end = w.object_pose();
  const double dx = end(0) - start(0), dy = end(1) - start(1), dth = skills::wrap_angle(end(5) - start(5));

  // The analytic motion brackets: the pressure under the box lies between uniform (limit-surface
  // constant c of the square, which the grid of support feet is scaled to) and concentrated at its
  // four corners (c = the corner distance, what box-on-box contacts give without the feet); the
  // contact point lies within the closed pads' half width of p_y.
  const double mu = 0.3;  // the skill model's pusher friction (sticking here for both brackets)
  double hd_lo = 1e9, hd_hi = -1e9, th_lo = 1e9, th_hi = -1e9, dist = 0.0;
  for (double c : {skills::limit_surface_c(0.12, 0.12), std::hypot(0.06, 0.06)})
    for (double p : {py - sim::pad_half_size(s)(0), py + sim::pad_half_size(s)(0)}) {
      double x = 0, y = 0, th = 0;
      const double dt = 1e-3;
      for (double t = 0; t < duration; t += dt) {
        const skills::PushMotion mo = skills::pusher_slider_motion(c, mu, -(h + r), p, vn, 0.0);
        x += dt * (std::cos(th) * mo.v.x() - std::sin(th) * mo.v.y());
        y += dt * (std::sin(th) * mo.v.x() + std::cos(th) * mo.v.y());
        th += dt * mo.omega;
      }
      hd_lo = std::min(hd_lo, std::atan2(y, x)), hd_hi = std::max(hd_hi, std::atan2(y, x));
      th_lo = std::min(th_lo, th), th_hi = std::max(th_hi, th);
      dist = std::max(dist, std::hypot(x, y));
    }
  INFO("p_y " << py << ": moved (" << dx << ", " << dy << "), turned " << dth << "; analytic heading [" << hd_lo << ", " << hd_hi
              << "], turn [" << th_lo << ", " << th_hi << "]");
  const double heading = std::atan2(dy, dx);
  CHECK(heading >= hd_lo - 1e-3);
  CHECK(heading <= hd_hi + 1e-3);
  CHECK(dth >= th_lo - 1e-3);
  CHECK(dth <= th_hi + 1e-3);
  // The pusher travels v_n T; the box at most that far, and in sticking contact all of it less the
  // hand's impedance lag (friction force / stiffness).
  const double lag = s.physics.friction_table_object * s.physics.object_mass_kg * 9.81 / s.physics.hand_stiffness;
  CHECK(std::hypot(dx, dy) <= vn * duration + 1e-3);
  CHECK(std::hypot(dx, dy) >= 0.8 * dist - lag);
}

TEST_CASE("the gripper lifts the block by friction and holds it for 2 s", "[sim]") {
  sim::SceneSpec s;
  s.name = "grip";
  s.object_size = {0.05, 0.05, 0.05};
  s.physics.object_mass_kg = 0.1;
  sim::SimWorld w(s);
  skills::Pose6 o;
  o << 0.5, 0.0, 0.025, 0.0, 0.0, 0.0;
  w.set_object_pose(o);
  sim::HandPose hand;
  hand.position << 0.5, 0.0, 0.05;  // the grasp point at the top face: the pads cover its upper 0.02 m
  w.set_hand(hand, 0.04);
  run(w, 0.2, [&](double) { w.command_hand(hand); });
  w.command_gripper(0.0);
  run(w, 0.5, [&](double) { w.command_hand(hand); });
  CHECK(w.pads_touch_object());
  sim::HandPose target = hand;
  const double lift = 0.1, v = 0.1;
  run(w, lift / v, [&](double) {
    Eigen::Matrix<double, 5, 1> vel = Eigen::Matrix<double, 5, 1>::Zero();
    vel(2) = v;
    target.position(2) = std::min(hand.position(2) + lift, target.position(2) + v * s.physics.control_period_s);
    w.command_hand(target, vel);
  });
  const double rel0 = w.object_pose()(2) - w.hand().position(2);
  run(w, 2.0, [&](double) { w.command_hand(target); });
  REQUIRE(w.fault().empty());
  const double rel1 = w.object_pose()(2) - w.hand().position(2);
  // Held: the block rose with the hand and did not slip during the hold, beyond the z servo's sag under
  // its weight and the contact softness (solimp width 1 mm).
  const double tol = s.physics.object_mass_kg * 9.81 / s.physics.hand_stiffness + 1e-3;
  CHECK(w.object_pose()(2) >= o(2) + lift - tol);
  CHECK(std::abs(rel1 - rel0) <= tol);
}

TEST_CASE("bad scale factors and unsound states are reported", "[sim]") {
  sim::SimWorld w(box_scene());
  CHECK_THROWS_WITH(w.scale_friction(std::nan("")), Catch::Contains("friction_scale"));
  CHECK_THROWS_WITH(w.scale_mass(-1.0), Catch::Contains("mass_scale"));
  CHECK(w.fault().empty());
  skills::Pose6 o;
  o << 0.5, 0.0, -3.0, 0.0, 0.0, 0.0;
  w.set_object_pose(o);
  CHECK(w.fault() == "object out of the world");
  sim::SceneSpec bad = box_scene();
  bad.object_size(1) = 0.0;
  CHECK_THROWS_WITH(sim::SimWorld(bad), Catch::Contains("object_size"));
}

TEST_CASE("each skill executes through the mapping its record names; an unknown mapping is an error", "[sim]") {
  const std::vector<std::string> mappings = sim::execution_mappings();
  for (const std::string& name : skills::skill_names()) {
    const std::string& mapping = skills::skill_record(name).execution;
    CHECK(std::find(mappings.begin(), mappings.end(), mapping) != mappings.end());
    CHECK_NOTHROW(sim::skill_execution(name));
  }
  skills::SkillRecord r = skills::skill_record("pull");
  r.name = "test_glide";
  r.execution = "glide";
  skills::register_skill(r);
  REQUIRE_THROWS_WITH(sim::skill_execution("test_glide"),
                      Catch::Contains("test_glide") && Catch::Contains("'glide'") && Catch::Contains("body_twist"));
  REQUIRE_THROWS_WITH(sim::skill_execution("no_such_skill"), Catch::Contains("unknown skill 'no_such_skill'"));
}

TEST_CASE("the hand takes a side grasp with its approach axis, whichever way up the pose is written", "[sim]") {
  // A side grasp (approach horizontal, pitch -pi/2) written with roll pi: the pose's x axis points up.
  // The hand (no roll joint) must keep the approach axis and turn only a half turn about it at most
  // (the pads are alike), never reverse the approach.
  sim::HandPose near;
  near.yaw = -3.14024, near.pitch = -1.57161;
  for (double roll : {-3.13374, 0.0, 3.1}) {
    const Eigen::Matrix3d R = skills::rotation_rpy(roll, -1.56999, 0.00135508);
    const sim::HandPose h = sim::hand_pose_from(Eigen::Vector3d::Zero(), R, near);
    const Eigen::Matrix3d H = skills::rotation_rpy(0.0, h.pitch, h.yaw);
    // R's approach axis is horizontal and H has no roll, so H can hold it exactly (round-off only).
    CHECK((H.col(2) - R.col(2)).norm() <= 1e-9);
  }
}

TEST_CASE("a closed pusher at a face leaves the box on the table when it moves away", "[sim]") {
  // The box against the wall, the closed pads pressed on its outer face (the end of a push to the
  // wall), then a transfer that opens the fingers (what a pivot's grasp asks for): opening them on the
  // face would drive a pad into it and lift the box by friction against the wall.
  const sim::SceneSpec s = wall_scene();
  sim::SimWorld w(s);
  sim::HandPose hand;
  const skills::Pose6 o = pusher_on_box_at_wall(w, 0.5, 0.001, hand);  // 1 mm into the face
  sim::Executor ex(w, sim::Perturbation{});
  REQUIRE(ex.grip(0.0, 0.3));
  REQUIRE(w.pads_touch_object());
  sim::HandPose away = hand;
  away.position(1) -= 0.1;
  REQUIRE(ex.transfer(away, s.physics.finger_open_m, false));
  // Resting all along (the trajectory samples, every 0.05 s): its centre at half its height, up to the
  // contact softness (solimp width 1 mm).
  REQUIRE_FALSE(ex.samples().empty());
  CHECK(highest_object(ex) <= o(2) + 1e-3);
}

TEST_CASE("pull grips across the axis parallel to the wall when its goal is at the wall, and grasps again when it lost the box", "[sim]") {
  const sim::SceneSpec s = wall_scene();
  sim::SimWorld w(s);
  skills::Pose6 o;
  o << 0.5, 0.1, 0.5 * s.object_size(2), 0.0, 0.0, 0.3;  // a square box, turned
  w.set_object_pose(o);
  sim::HandPose far;
  far.position << 0.3, -0.2, 0.2;
  w.set_hand(far, 0.0);
  const sim::SkillExecution& pull = sim::skill_execution("pull");
  sim::Observation obs;
  obs.object = w.object_pose();
  obs.hand = w.hand();
  // The goal: flush with the wall at yaw pi/2 (one of pull_wall's), so the box turns by pi/2 - 0.3.
  // The pads close along the hand's y axis (-sin yaw, cos yaw); of the box's two face pairs (equal,
  // the box is square) the one whose normal will be along world x at the goal is chosen, so that no
  // pad ends between the box and the wall: now that normal is at 0.3 + pi/2.
  sim::SegmentGoal g;
  g.planar << 0.5, s.wall_y - 0.5 * s.object_size(1), 0.5 * kPi;
  for (double goal_yaw : {0.5 * kPi, 0.0}) {
    g.planar(2) = goal_yaw;
    const sim::HandPose grip = pull.contact(w, obs, g);
    const double closing = std::atan2(std::cos(grip.yaw), -std::sin(grip.yaw));
    CHECK(std::abs(std::cos(closing - o(5) + goal_yaw)) >= 1.0 - 1e-9);
  }
  // Away from the wall both axes are clear: the square box is gripped across either face pair.
  g.planar(1) = 0.0;
  const sim::HandPose free = pull.contact(w, obs, g);
  CHECK(std::abs(std::sin(2.0 * (std::atan2(std::cos(free.yaw), -std::sin(free.yaw)) - o(5)))) <= 1e-9);
  // The hand holds nothing: the pull asks for a transfer that grasps the box where it is.
  const Eigen::VectorXd state = pull.state(w, obs, g);
  const sim::Command c = pull.command(w, obs, g, state, Eigen::Vector3d(0.1, 0.0, 0.0), s.physics.control_period_s, obs.hand);
  CHECK(c.transfer);
  CHECK(c.grasp);
  CHECK(c.opening == s.physics.finger_open_m);
  CHECK((c.target.position.head<2>() - o.head<2>()).norm() <= 1e-12);
}

TEST_CASE("closed fingers press with grip_force on a thin handle as on the block", "[sim]") {
  // A force-limited position servo aimed at the closed position pushes with gain x opening only: on
  // the hook's 0.02 m handle that would be 2000 N/m x 0.01 m = 20 N, below the 30 N limit.
  sim::SceneSpec s = tool_scene("squeeze");
  sim::SimWorld w(s);
  const Eigen::Vector3d hook(0.3, -0.2, 0.0);
  w.set_tool_pose(hook);
  skills::Pose6 block;
  block << 0.8, 0.2, 0.025, 0.0, 0.0, 0.0;
  w.set_object_pose(block);
  const auto finger_forces = [&] {
    std::vector<double> f;
    for (const char* name : sim::names::kFingers) f.push_back(w.data()->actuator_force[mj_name2id(w.model(), mjOBJ_ACTUATOR, name)]);
    return f;
  };
  sim::HandPose hand;
  hand.position << hook(0) + 0.2, hook(1), s.table_z + s.hook_height;
  w.set_hand(hand, 0.5 * s.hook_thickness + 0.005);
  w.command_gripper(0.0);
  run(w, 0.5, [&](double) { w.command_hand(hand); });
  REQUIRE(w.pads_touch_hook());
  // The servo's force is clipped to the limit exactly.
  for (double f : finger_forces()) CHECK(std::abs(f) == Approx(s.physics.grip_force_n).epsilon(1e-12));
  hand.position << block(0), block(1), block(2) + 0.025;
  w.set_hand(hand, 0.5 * s.object_size(0) + 0.005);
  w.command_gripper(0.0);
  run(w, 0.5, [&](double) { w.command_hand(hand); });
  REQUIRE(w.pads_touch_object());
  for (double f : finger_forces()) CHECK(std::abs(f) == Approx(s.physics.grip_force_n).epsilon(1e-12));
}

TEST_CASE("a hook carried by its handle's end clears a block it passes over, drooping in the pads", "[sim]") {
  // Held near one end, the hook swings down in the pads once the table no longer carries its far
  // end; the transfer must clear the block by what hangs below the hand then, not as it lay.
  sim::SceneSpec s = tool_scene("hook");
  // Heavy enough that its weight's torque about the grasp (about 0.3 kg x 9.81 x 0.23 m = 0.7 N m)
  // exceeds what the pads' torsional friction holds (2 x 0.01 mu_f x 30 N = 0.5 N m): it droops.
  s.physics.hook_mass_kg = 0.3;
  sim::SimWorld w(s);
  const Eigen::Vector3d hook(0.3, -0.2, 0.0);  // corner; the handle runs along +x to x = 0.7
  w.set_tool_pose(hook);
  skills::Pose6 block;
  block << 0.35, 0.0, 0.025, 0.0, 0.0, 0.0;  // where the hook's corner and bar pass
  w.set_object_pose(block);
  sim::HandPose hand;
  hand.position << hook(0) + s.hook_handle - 0.01, hook(1), s.table_z + s.hook_height;
  w.set_hand(hand, 0.5 * s.hook_thickness);
  sim::Executor ex(w, sim::Perturbation{});
  REQUIRE(ex.grip(0.0, 0.4));
  REQUIRE(w.pads_touch_hook());
  sim::HandPose there = hand;
  there.position(1) += 0.4;
  REQUIRE(ex.transfer(there, -1.0, false));
  // Untouched: the block where it was, up to the contact softness (solimp width 1 mm).
  CHECK((w.object_pose().head<3>() - block.head<3>()).norm() <= 1e-3);
}

TEST_CASE("a pusher switching to another face goes round the box in the plane without touching it", "[sim]") {
  // The push model's face switch takes no time; lifting over the box took seconds a switch. Round
  // the box at its mid-height, the closed pads clear it: it does not move.
  sim::SceneSpec s = box_scene();
  sim::SimWorld w(s);
  const skills::Pose6 o = rest_box(w, 0.4);
  const sim::SkillExecution& push = sim::skill_execution("push");
  sim::SegmentGoal g;
  g.planar << 0.6, 0.0, 0.0;
  // The pusher touching face 0 (the box's -x face) at p_y = 0.02.
  const double c = std::cos(o(5)), sn = std::sin(o(5)), back = 0.5 * s.object_size(0) + s.pusher_radius;
  sim::HandPose h;
  h.position << o(0) - back * c - 0.02 * sn, o(1) - back * sn + 0.02 * c, o(2);
  h.yaw = o(5) - 0.5 * kPi;
  w.set_hand(h, 0.0);
  sim::Executor ex(w, sim::Perturbation{});
  ex.grip(0.0, 0.2);
  for (int face : {1, 2, 3}) {
    const sim::Observation obs = ex.truth();
    const Eigen::VectorXd state = push.state(w, obs, g);
    REQUIRE(state(5) == Approx(face == 1 ? 0 : face - 1));
    const sim::Command cmd = push.command(w, obs, g, state, Eigen::Vector3d(0.05, 0.0, face), s.physics.control_period_s, obs.hand);
    REQUIRE(cmd.transfer);
    REQUIRE_FALSE(cmd.via.empty());
    double lowest = 1e9, highest = -1e9;
    for (const sim::HandPose& v : cmd.via) lowest = std::min(lowest, v.position(2)), highest = std::max(highest, v.position(2));
    CHECK(highest - lowest <= 1e-12);
    REQUIRE(ex.move_through(cmd.via, cmd.target));
    // At the new face, in the plane, and the box where it was (within the contacts' softness, 1 mm).
    const Eigen::VectorXd after = push.state(w, ex.truth(), g);
    CHECK(after(5) == face);
    CHECK(after(3) <= 0.01);
    CHECK((w.object_pose().head<2>() - o.head<2>()).norm() <= 1e-3);
    CHECK(std::abs(skills::wrap_angle(w.object_pose()(5) - o(5))) <= 1e-2);
    for (const std::string& p : w.touching_pairs()) CHECK(p.find("pad") == std::string::npos);
  }
}

TEST_CASE("a pusher's way round the box stops short when the box is pushed meanwhile", "[sim]") {
  // The way round is made for the box where it was seen; a disturbance that slides the box on may
  // put it across the way (the pusher then drove the box over the table's edge).
  sim::SceneSpec s = box_scene();
  const sim::SkillExecution& push = sim::skill_execution("push");
  sim::SegmentGoal g;
  g.planar << 0.6, 0.0, 0.0;
  skills::Pose6 o;
  const auto switch_to_face_1 = [&](const sim::Perturbation& p, bool halting) {
    sim::SimWorld w(s);
    o = rest_box(w, 0.0);
    sim::HandPose h;
    h.position << o(0) - 0.5 * s.object_size(0) - s.pusher_radius, 0.0, o(2);
    h.yaw = -0.5 * kPi;
    w.set_hand(h, 0.0);
    sim::Executor ex(w, p);
    ex.grip(0.0, 0.2);
    const sim::Observation obs = ex.truth();
    const sim::Command cmd = push.command(w, obs, g, push.state(w, obs, g), Eigen::Vector3d(0.05, 0.0, 1), s.physics.control_period_s, obs.hand);
    REQUIRE(cmd.via_clearance > 0.0);
    REQUIRE(ex.move_through(cmd.via, cmd.target, halting ? cmd.via_clearance : 0.0));
    return std::make_pair((w.hand().position - cmd.target.position).norm(), (w.object_pose().head<2>() - o.head<2>()).norm());
  };
  // Undisturbed, the way is followed to its end either way.
  CHECK(switch_to_face_1(sim::Perturbation{}, true).first <= 0.002);
  // Pushed towards -y (where the way round goes) for 0.3 s as the switch starts.
  sim::Perturbation p;
  p.push_force_n << 0.0, -0.7 * 9.81 * s.physics.object_mass_kg, 0.0;
  p.push_start_s = 0.25;
  p.push_duration_s = 0.3;
  const auto [short_of_end, box_moved] = switch_to_face_1(p, true);
  CHECK(box_moved > 0.01);
  CHECK(short_of_end > 0.02);
  // Without the check the hand goes on to the end of the stale way.
  CHECK(switch_to_face_1(p, false).first <= 0.002);
}

TEST_CASE("the support guard keeps a pushed box's centre far enough inside the table edge that it does not tip", "[sim]") {
  sim::SceneSpec s = box_scene();
  sim::SimWorld w(s);
  skills::Pose6 o;
  // The box resting on the table: its centre's height sets the margin mu h.
  const double mu_h = s.physics.friction_table_object * 0.5 * s.object_size(2);
  o << s.table_x_hi - 0.1, 0.0, 0.5 * s.object_size(2), 0.0, 0.0, 0.0;
  w.set_object_pose(o);
  const sim::SkillExecution& push = sim::skill_execution("push");
  using Row = Eigen::RowVectorXd;
  const auto state_at = [](double x, double y) {
    Row r = Row::Zero(6);
    r(0) = x, r(1) = y;
    return r;
  };
  SECTION("a goal on the table: no step towards the edge, any step away from it") {
    sim::SegmentGoal g;
    g.planar << s.table_x_hi - 0.1, 0.0, 0.0;
    const auto ok = sim::support_guard(w, push, g);
    REQUIRE(ok);
    // 0.01 m from the edge, beyond the margin: no step outwards, any step inwards or along the edge.
    REQUIRE(0.01 < mu_h);
    const Row now = state_at(0.09, 0.0);
    CHECK_FALSE(ok(now, state_at(0.091, 0.0)));
    CHECK(ok(now, state_at(0.089, 0.0)));
    CHECK(ok(now, state_at(0.09, 0.01)));
    // Inside the margin, a step that stays inside it after twice its length is allowed.
    const Row inside = state_at(0.1 - mu_h - 0.01, 0.0);
    CHECK(ok(inside, state_at(0.1 - mu_h - 0.006, 0.0)));
    CHECK_FALSE(ok(inside, state_at(0.1 - mu_h - 0.004, 0.0)));
  }
  SECTION("a goal nearer the edge than the margin: steps up to the goal's overhang are allowed") {
    sim::SegmentGoal g;
    g.planar << s.table_x_hi - 0.005, 0.0, 0.0;
    const auto ok = sim::support_guard(w, push, g);
    const Row now = state_at(-0.015, 0.0);
    CHECK(ok(now, state_at(-0.01, 0.0)));
    CHECK_FALSE(ok(now, state_at(0.0, 0.0)));  // carried on by as much again: beyond the goal
  }
  SECTION("a mapping that does not place the object has no guard") {
    sim::SegmentGoal g;
    CHECK_FALSE(sim::support_guard(w, sim::skill_execution("pick"), g));
  }
}

TEST_CASE("a carry ends as dropped once the body has left the pads, and goes on while it is held", "[sim]") {
  // Carrying, the hand's goal is the body's goal composed with the grasp as observed: with nothing
  // in the pads that goal moves with the hand and the segment would circle until its horizon.
  const sim::SceneSpec s = tool_scene("carry");
  const sim::SkillExecution& place = sim::skill_execution("place");
  const auto skill = skills::skill_record("place").make(nlohmann::json::object());
  const int actions = skill->action_grid().dims();
  const policy::PolicyFunction still = [actions](const tt::PointBatch& x, tt::PointBatch& u) { u = tt::PointBatch::Zero(x.rows(), actions); };
  Eigen::VectorXd start = Eigen::VectorXd::Zero(skill->state_grid().dims());
  start(2) = 0.05;  // 5 cm above the goal: a still policy does not reach it
  const auto carry = [&](bool let_go) {
    sim::SimWorld w(s);
    const auto st = place.stage(w, start, true);
    REQUIRE(st);
    sim::Executor ex(w, sim::Perturbation{});
    REQUIRE(ex.grip(st->fingers, 0.3));
    REQUIRE(w.pads_touch_object());
    if (let_go) REQUIRE(ex.grip(s.physics.finger_open_m, 0.5));
    return ex.run_segment(*skill, still, place, st->goal, 2.0);
  };
  const sim::SegmentResult held = carry(false);
  CHECK(held.end == "horizon");
  const sim::SegmentResult dropped = carry(true);
  CHECK(dropped.end == "dropped");
  CHECK(dropped.duration_s < 0.5);
}

TEST_CASE("a pull grasps the top face where the object resting on the table has it, whatever height is observed", "[sim]") {
  const sim::SceneSpec s = box_scene();
  sim::SimWorld w(s);
  const skills::Pose6 o = rest_box(w, 0.3);
  const sim::SkillExecution& pull = sim::skill_execution("pull");
  sim::SegmentGoal g;
  g.planar << 0.4, 0.0, 0.0;
  sim::Observation seen;
  seen.object = o;
  seen.hand = w.hand();
  const double at_rest = pull.contact(w, seen, g).position(2);
  seen.object(2) += 0.005;  // observed 5 mm high (noise, or the pads lifted it a little)
  CHECK(pull.contact(w, seen, g).position(2) == Approx(at_rest).margin(1e-12));
}

TEST_CASE("a closed pusher pressed deep into a box against the wall backs off until it leaves the face before it lifts", "[sim]") {
  // A push to the wall ends with the pusher pressing the clamped box, here 3 cm off the face's centre
  // (so that backing off away from the box's centre is partly sideways); the soft contact lets the
  // pads sink in by more than one backoff. Lifted from there, the pads dragged the box up the wall.
  const sim::SceneSpec s = wall_scene();
  sim::SimWorld w(s);
  sim::HandPose hand;
  const skills::Pose6 o = pusher_on_box_at_wall(w, 0.53, 0.0, hand);
  sim::Executor ex(w, sim::Perturbation{});
  REQUIRE(ex.grip(0.0, 0.2));
  // Press: the hand's target 4 cm into the face for 1 s.
  sim::HandPose into = hand;
  into.position(1) += 0.04;
  run(w, 1.0, [&](double) { w.command_hand(into, Eigen::Matrix<double, 5, 1>::Zero()); });
  const double sunk = w.hand().position(1) - hand.position(1);
  REQUIRE(w.pads_touch_object());
  REQUIRE(sunk > s.physics.backoff_m);  // deeper than one backoff: what the case is about
  sim::HandPose up = w.hand();
  up.position(1) -= 0.1;
  REQUIRE(ex.transfer(up, -1.0, false));
  REQUIRE_FALSE(ex.samples().empty());
  CHECK(highest_object(ex) <= o(2) + 1e-3);
}
