// A skill tried alone in MuJoCo (lsp-train eval --physics): starts staged in a domain's scene, the
// scene built from geometry.json alone as the planner builds it, and what the scene cannot show.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "common/sim/domain_scene.hpp"
#include "common/sim/skill_trial.hpp"
#include "common/skills/registry.hpp"

using namespace lsp;

namespace {

// A proportional controller for pull's (x, y, theta) in the goal frame, clipped to its action box:
// it drives any start inside the box to the goal in the skill's own model.
policy::PolicyFunction proportional(const skills::Skill& skill) {
  return [&skill](const tt::PointBatch& x, tt::PointBatch& u) {
    u.resize(x.rows(), skill.action_grid().dims());
    for (Eigen::Index p = 0; p < x.rows(); ++p)
      for (int k = 0; k < 3; ++k) u(p, k) = std::clamp(-2.0 * x(p, k), skill.action_grid().axis(k).lo(), skill.action_grid().axis(k).hi());
  };
}

}  // namespace

TEST_CASE("the scene of a domain from geometry.json alone: the table edge, the wall, the arm's reach beyond the planner's", "[sim]") {
  const sim::SceneSpec pm = sim::domain_scene_file(LSP_DOMAINS_DIR "/pm/geometry.json");
  CHECK(pm.has_tool);
  CHECK(pm.reach == Approx(0.7 + pm.physics.reach_margin_m));
  CHECK(pm.physics.reach_margin_m > 0.0);
  const sim::SceneSpec ppm = sim::domain_scene_file(LSP_DOMAINS_DIR "/ppm/geometry.json");
  CHECK(ppm.table_x_hi == Approx(0.7));  // cut at the edge
  CHECK(ppm.has_wall);
  CHECK_THROWS_WITH(sim::domain_scene_file(LSP_DOMAINS_DIR "/nowhere/geometry.json"), Catch::Contains("nowhere") && Catch::Contains("cannot open"));
}

TEST_CASE("pull tried alone: staged starts reach the goal, starts off the table are not staged, a pivot needs a wall", "[sim]") {
  const sim::SceneSpec npm = sim::domain_scene_file(LSP_DOMAINS_DIR "/npm/geometry.json");
  const auto pull = skills::skill_record("pull").make(nlohmann::json::object());
  tt::PointBatch starts(3, 3);
  starts << 0.1, -0.05, 0.4,   // on the table, turned
      -0.05, 0.1, -0.3,        // on the table
      0.45, 0.0, 0.0;          // 0.95 m: past the table's far end (0.8 m)
  const std::vector<sim::TrialOutcome> r = sim::trial_skill(*pull, proportional(*pull), npm, starts, 20.0);
  REQUIRE(r.size() == 3);
  for (int i = 0; i < 2; ++i) {
    INFO("start " << i << " ended " << r[i].end);
    CHECK(r[i].staged);
    // As staged: the object where the start puts it (the hand's grasp does not move it by more than
    // the contacts' softness, 1 mm) ...
    CHECK((r[i].start.head<2>() - starts.row(i).head<2>().transpose()).norm() <= 2e-3);
    // ... and the proportional pull drags it into pull's success region.
    CHECK(r[i].success);
  }
  CHECK_FALSE(r[2].staged);

  sim::SceneSpec open = npm;
  open.has_wall = false;
  const auto pivot = skills::skill_record("pivot").make(nlohmann::json::object());
  tt::PointBatch b(1, 2);
  b << 0.0, 1.0;
  const policy::PolicyFunction still = [](const tt::PointBatch& x, tt::PointBatch& u) { u = tt::PointBatch::Zero(x.rows(), 1); };
  CHECK_FALSE(sim::trial_skill(*pivot, still, open, b, 1.0).front().staged);
}

TEST_CASE("pick tried alone from a hand pitched beyond a quarter turn: the state is the roll-free one, and the goal is reached", "[sim]") {
  // A hand pitched by more than pi/2 (pads up) has roll-pitch-yaw triples (pi, pi - p, y + pi) and
  // (0, p, y); the hand has no roll joint, so only the second can be regulated away.
  const sim::SceneSpec pm = sim::domain_scene_file(LSP_DOMAINS_DIR "/pm/geometry.json");
  const auto pick = skills::skill_record("pick").make(nlohmann::json::object());
  const policy::PolicyFunction proportional6 = [&](const tt::PointBatch& x, tt::PointBatch& u) {
    u.resize(x.rows(), pick->action_grid().dims());
    for (Eigen::Index p = 0; p < x.rows(); ++p)
      for (int k = 0; k < 6; ++k)
        u(p, k) = std::clamp(-2.0 * x(p, k), pick->action_grid().axis(k).lo(), pick->action_grid().axis(k).hi());
  };
  tt::PointBatch starts(2, 6);
  starts << 0.1, -0.1, 0.2, 0.0, 2.5, 0.4,  //
      -0.1, 0.05, 0.25, 0.0, -2.2, -1.0;
  const std::vector<sim::TrialOutcome> r = sim::trial_skill(*pick, proportional6, pm, starts, 15.0);
  for (int i = 0; i < 2; ++i) {
    INFO("start " << i << " ended " << r[i].end);
    REQUIRE(r[i].staged);
    // Staged as drawn: the pitch beyond pi/2 kept, no roll (to the hand's settling, well under 1e-2).
    CHECK(std::abs(r[i].start(3)) < 1e-2);
    CHECK(std::abs(r[i].start(4) - starts(i, 4)) < 1e-2);
    CHECK(r[i].success);
  }
}
