// Bad input to the simulated execution: the physics section, the perturbation and an unsound
// simulation all end in a clear error naming the field, or a reported failure, never a crash or a hang.
#include <cmath>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "common/sim/executor.hpp"
#include "common/sim/physics.hpp"
#include "common/skills/registry.hpp"

using namespace lsp;
using Catch::Contains;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json entry(double v, const char* unit) { return {{"value", v}, {"unit", unit}, {"source", "test"}}; }

std::string physics_error(const nlohmann::json& section) {
  try {
    sim::parse_physics(section, "geo.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string perturbation_error(const sim::Perturbation& p) {
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a bad physics section is refused with the file, the key and the problem", "[sim]") {
  CHECK(physics_error({{"friction_table_object", entry(0.35, "1")}, {"reach_margin", entry(0.03, "m")}}).empty());
  CHECK_THAT(physics_error({{"friction_table_object", entry(-0.1, "1")}}), Contains("geo.json: physics.friction_table_object.value") && Contains("outside"));
  CHECK_THAT(physics_error({{"object_mass", entry(0.5, "g")}}), Contains("physics.object_mass.unit") && Contains("\"kg\""));
  CHECK_THAT(physics_error({{"grip", entry(30, "N")}}), Contains("physics.grip: unknown key") && Contains("grip_force"));
  CHECK_THAT(physics_error({{"grip_force", {{"value", 30}, {"unit", "N"}}}}), Contains("physics.grip_force.source"));
  CHECK_THAT(physics_error({{"reach_margin", entry(-0.01, "m")}}), Contains("physics.reach_margin.value"));
  CHECK_THAT(physics_error({{"timestep", entry(0.005, "s")}, {"control_period", entry(0.002, "s")}}), Contains("control_period"));
}

TEST_CASE("NaN, negative and huge perturbations are refused naming the field", "[sim]") {
  CHECK(perturbation_error(sim::Perturbation{}).empty());
  for (double bad : {kNaN, -1.0, 0.0, 11.0}) {
    sim::Perturbation p;
    p.friction_scale = bad;
    CHECK_THAT(perturbation_error(p), Contains("friction_scale"));
    p = sim::Perturbation{};
    p.mass_scale = bad;
    CHECK_THAT(perturbation_error(p), Contains("mass_scale"));
  }
  sim::Perturbation p;
  p.observation_noise = kNaN;
  CHECK_THAT(perturbation_error(p), Contains("observation_noise"));
  p = sim::Perturbation{};
  p.push_force_n << 1e9, 0.0, 0.0;
  CHECK_THAT(perturbation_error(p), Contains("push_force") && Contains("100"));
  p.push_force_n << kNaN, 0.0, 0.0;
  CHECK_THAT(perturbation_error(p), Contains("push_force"));
  p = sim::Perturbation{};
  p.push_duration_s = kNaN;
  CHECK_THAT(perturbation_error(p), Contains("push_duration"));
  p = sim::Perturbation{};
  p.push_start_s = kNaN;
  CHECK_THAT(perturbation_error(p), Contains("push_start"));
  // The executor refuses them too, before touching the world.
  sim::SceneSpec s;
  sim::SimWorld w(s);
  p = sim::Perturbation{};
  p.mass_scale = -2.0;
  CHECK_THROWS_WITH(sim::Executor(w, p), Contains("mass_scale"));
}

TEST_CASE("a simulation that goes unsound ends the segment with a reported fault", "[sim]") {
  sim::SceneSpec s;
  sim::SimWorld w(s);
  sim::Executor ex(w, sim::Perturbation{});
  const auto skill = skills::skill_record("pull").make(nlohmann::json::object());
  const policy::PolicyFunction still = [](const tt::PointBatch& x, tt::PointBatch& u) { u = tt::PointBatch::Zero(x.rows(), 3); };
  skills::Pose6 lost;
  lost << 0.5, 0.0, kNaN, 0.0, 0.0, 0.0;  // what a diverged step leaves
  w.set_object_pose(lost);
  sim::SegmentGoal g;
  g.planar << 0.5, 0.0, 0.0;
  const sim::SegmentResult r = ex.run_segment(*skill, still, sim::skill_execution("pull"), g, 5.0);
  CHECK_FALSE(r.success);
  CHECK_THAT(r.end, Contains("fault") && Contains("non-finite"));
  CHECK(r.duration_s < 1.0);  // ended at the first period, not at the horizon
  CHECK_THAT(ex.failure(), Contains("fault"));
  // Once failed, nothing runs again.
  CHECK_FALSE(ex.transfer(w.hand(), -1.0, false));
  CHECK_FALSE(ex.grip(0.0, 1.0));
}
