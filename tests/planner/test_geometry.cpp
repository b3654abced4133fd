// geometry.json parsing: the three domains load, and malformed specs give errors naming the field.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include <Eigen/Geometry>

#include "common/skills/frames.hpp"
#include "planner/core/geometry.hpp"
#include "planner/core/objective.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;
using nlohmann::json;

namespace {

json load(const std::string& d) {
  std::ifstream in(test::domains_dir() + "/" + d + "/geometry.json");
  return json::parse(in);
}

}  // namespace

TEST_CASE("the domain geometries load and cover the operators", "[geometry]") {
  const DomainGeometry npm = load_geometry(test::domains_dir() + "/npm/geometry.json");
  CHECK(npm.dims() == 12);
  CHECK(npm.operators.size() == 4);
  const auto& pw = npm.op("push_wall");
  CHECK(pw.skill == "push");
  REQUIRE(pw.vars.at("yaw").values.size() == 4);
  CHECK(pw.vars.at("yaw").values[1] == Approx(-M_PI / 2));
  CHECK(pw.vars.at("y").rule == "flush_wall");
  const DomainGeometry pm = load_geometry(test::domains_dir() + "/pm/geometry.json");
  CHECK(pm.dims() == 15);
  CHECK(pm.op("pull_tool").kind == "tool_pull");
  REQUIRE_THROWS_WITH(pm.op("fly"), Catch::Contains("no geometric spec for operator 'fly'"));
}

TEST_CASE("malformed geometry names the field", "[geometry]") {
  json j = load("npm");
  j["operators"]["push_wall"]["kind"] = "teleport";
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("operators.push_wall.kind") && Catch::Contains("teleport"));
  j = load("npm");
  j["operators"]["pivot"]["skill"] = "pick";
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("operators.pivot.skill") && Catch::Contains("allowed: pivot"));
  j = load("npm");
  j["scene"].erase("wall_y");
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("flush_wall") && Catch::Contains("scene.wall_y"));
  j = load("npm");
  j["operators"]["pull_center"]["vars"]["x"] = {{"range", {0.7, 0.2}}};
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("operators.pull_center.vars.x.range") && Catch::Contains("lo <= hi"));
  j = load("npm");
  j["initial"]["object"] = {0.5, 0.0};
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("initial.object") && Catch::Contains("6 numbers"));
  j = load("npm");
  j["initial"]["object"][0] = 5.0;
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("initial") && Catch::Contains("object.x") && Catch::Contains("outside the workspace"));
  j = load("npm");
  j["operators"]["pivot"]["constraints"] = {"levitate"};
  REQUIRE_THROWS_WITH(parse_geometry(j), Catch::Contains("operators.pivot.constraints") && Catch::Contains("levitate"));
}

TEST_CASE("the long-horizon kinematics of NPM: push to the wall, pivot, pull", "[geometry]") {
  const DomainGeometry g = load_geometry(test::domains_dir() + "/npm/geometry.json");
  const auto lib = test::synthetic_library();
  Target t{g.initial, {kOx}};
  SkeletonObjective obj(g, lib, {"push_wall", "pivot", "pull_center"}, g.initial, t);
  // Variables: push_wall x, yaw; pull_center x, y, yaw (pivot's beta_goal is a one-value category).
  REQUIRE(obj.num_variables() == 6);
  Eigen::VectorXd z(6);
  z << 0.45, 0.0, M_PI / 2, 0.5, 0.0, 0.3;
  const Evaluation ev = obj.details(z);
  REQUIRE(ev.subgoals.size() == 3);
  // Flush: a 0.12 m wide box at yaw 0 touches the wall y = 0.35 at y = 0.29.
  CHECK(ev.subgoals[0](kOy) == Approx(0.29));
  CHECK(ev.subgoals[0](kOx) == Approx(0.45));
  // A quarter turn about the wall edge (box half extents 0.06 across, 0.04 up): centre (l2, l1) from the
  // corner = 0.04 from the wall and 0.06 high; yaw 0 -> roll = +pi/2.
  CHECK(ev.subgoals[1](kOy) == Approx(0.35 - 0.04));
  CHECK(ev.subgoals[1](kOz) == Approx(0.06));
  CHECK(ev.subgoals[1](kOroll) == Approx(M_PI / 2));
  CHECK(ev.subgoals[1](kOpitch) == Approx(0.0).margin(1e-12));
  // Pulled to (0.5, 0, yaw 0.3), still standing on the former wall face.
  CHECK(ev.subgoals[2](kOx) == Approx(0.5));
  CHECK(ev.subgoals[2](kOz) == Approx(0.06));
  CHECK(ev.subgoals[2](kOyaw) == Approx(0.3));
  CHECK(ev.violation == Approx(0.0).margin(1e-12));
  // Not flush (yaw 0.3 is not a quarter turn): pivot's flush_wall constraint is violated by 0.3.
  SkeletonObjective bad(g, lib, {"pull_center", "pivot"}, g.initial, t);
  Eigen::VectorXd zb(bad.num_variables());
  zb << 0.5, 0.0, 0.3, M_PI / 2;
  CHECK(bad.details(zb).violation > 0.2);
  // The structural bound: after push_wall alone roll stays 0, so a target with roll pi/2 is >= pi/2 away.
  Target flipped{g.initial, {kOroll}};
  flipped.value(kOroll) = M_PI / 2;
  SkeletonObjective only_push(g, lib, {"push_wall"}, g.initial, flipped);
  CHECK(only_push.error_lower_bound() == Approx(M_PI / 2));
  SkeletonObjective full(g, lib, {"push_wall", "pivot", "pull_center"}, g.initial, flipped);
  CHECK(full.error_lower_bound() == Approx(0.0).margin(1e-12));
}

TEST_CASE("pivot's roll-pitch-yaw update is the world rotation Rx(beta) of the flush box", "[geometry]") {
  const DomainGeometry g = load_geometry(test::domains_dir() + "/npm/geometry.json");
  const auto lib = test::synthetic_library();
  Target t{g.initial, {kOx}};
  SkeletonObjective obj(g, lib, {"push_wall", "pivot"}, g.initial, t);
  for (double yaw : {-M_PI, -M_PI / 2, 0.0, M_PI / 2}) {
    Eigen::VectorXd z(3);
    z << 0.5, yaw, M_PI / 2;
    const Evaluation ev = obj.details(z);
    const Eigen::VectorXd& x = ev.subgoals[1];
    // Top tipping away from the wall (wall at +y): a positive rotation about world x.
    const Eigen::Matrix3d expect = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                   lsp::skills::rotation_rpy(0.0, 0.0, yaw);
    const Eigen::Matrix3d got = lsp::skills::rotation_rpy(x(kOroll), x(kOpitch), x(kOyaw));
    INFO("yaw " << yaw);
    // Both are products of exact quarter-turn rotations: equal to round-off.
    CHECK((got - expect).cwiseAbs().maxCoeff() < 1e-12);
    // The body z axis (old top) now points away from the wall (-y).
    CHECK(got(1, 2) == Approx(-1.0));
  }
}

TEST_CASE("PM kinematics: the hook is placed behind the block and pulls it towards the robot", "[geometry]") {
  const DomainGeometry g = load_geometry(test::domains_dir() + "/pm/geometry.json");
  const auto lib = test::synthetic_library();
  Target t{g.initial, {kOx}};
  SkeletonObjective obj(g, lib, {"pick_tool", "place_toolmove", "pull_tool", "place_tool"}, g.initial, t);
  REQUIRE(obj.num_variables() == 3);  // s, angle, distance
  Eigen::VectorXd z(3);
  z << 0.35, 0.0, 0.3;
  const Evaluation ev = obj.details(z);
  const Eigen::VectorXd& placed = ev.subgoals[1];
  const double bx = placed(kOx) - placed(kTx), by = placed(kOy) - placed(kTy);
  const double c = std::cos(placed(kTyaw)), s = std::sin(placed(kTyaw));
  // Block in the tool frame: (d, bar / 2), d = the block's support along the pulling direction u plus half
  // the bar thickness: 0.025 (|u_x| + |u_y|) + 0.01 for the axis-aligned 0.05 m block.
  CHECK(c * bx + s * by == Approx(0.025 * (std::abs(c) + std::abs(s)) + 0.01));
  CHECK(-s * bx + c * by == Approx(0.075));
  // Angle 0: the handle (tool +x) points from the block towards the base.
  CHECK(std::atan2(-g.initial(kOy), -g.initial(kOx)) == Approx(placed(kTyaw)));
  // The gripper holds the handle 0.35 m from the corner.
  CHECK(std::hypot(placed(kEx) - placed(kTx), placed(kEy) - placed(kTy)) == Approx(0.35));
  // Pulled by 0.3 m along the handle: the block is 0.3 m closer to the base (it moves radially).
  const Eigen::VectorXd& pulled = ev.subgoals[2];
  CHECK(std::hypot(pulled(kOx), pulled(kOy)) == Approx(std::hypot(g.initial(kOx), g.initial(kOy)) - 0.3));
  // Gamma of the release (place skill): the start pose in the lifted goal frame is 0.1 m below it; the
  // same as frames.hpp's se3_in_frame gives.
  const lsp::skills::Pose6 before = pulled.segment<6>(kEx), after = ev.subgoals[3].segment<6>(kEx);
  const lsp::skills::Pose6 rel = lsp::skills::se3_in_frame(before, after);
  REQUIRE(ev.segment_states[3].size() == 1);
  CHECK((ev.segment_states[3][0] - rel).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(rel(2) == Approx(-0.1));
  // Released: the gripper lifts 0.1 m, the hook stays.
  CHECK(ev.subgoals[3](kEz) == Approx(pulled(kEz) + 0.1));
  CHECK(ev.subgoals[3](kTx) == pulled(kTx));
  // Reach: the grasp 0.35 m along the handle from a corner ~0.94 m out is within 0.7 m; with s = 0.05
  // it is not, and the violation says by how much.
  Eigen::VectorXd near = z;
  near(0) = 0.05;
  CHECK(obj.details(z).violation == Approx(0.0).margin(1e-12));
  CHECK(obj.details(near).violation > 0.1);
}
