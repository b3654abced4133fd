// A skill that exists only in this test: "slide", a planar pose regulation (the pull MDP's dynamics
// under another name) run by an operator of the existing planar kind. Registered here, trained with
// the tiny profile, stored, loaded by the planner, planned with in a one-operator test domain and
// executed in MuJoCo with the execution mapping its record names — adding a skill needs its MDP, its
// record, its profile entry and the domain's data, nothing else.

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <string>

#include "common/skills/frames.hpp"
#include "common/skills/registry.hpp"
#include "common/skills/velocity_skill.hpp"
#include "planner/execution/plan_execution.hpp"
#include "planner/core/planner.hpp"
#include "tests/temp_dir.hpp"
#include "trainer/ttpi/skill_store.hpp"

using namespace lsp;

namespace {

skills::SkillRecord slide_record() {
  skills::SkillRecord r;
  r.name = "slide";
  r.make = [](const nlohmann::json& o) { return std::make_unique<skills::VelocitySkill>("slide", skills::VelocitySkill::Space::planar, o); };
  r.state_dims = 3, r.world_dims = 3;
  r.position_columns = {0, 1}, r.angle_columns = {2}, r.observed_columns = {0, 1, 2};
  r.residual = [](const Eigen::RowVectorXd& s) { return skills::regulated_residual(s, {0, 1, 2}, {2}); };
  r.gamma = [](const double* start, const double* goal, double* out) {
    const Eigen::Vector3d s = skills::se2_in_frame(Eigen::Vector3d(start[0], start[1], start[2]), Eigen::Vector3d(goal[0], goal[1], goal[2]));
    out[0] = s(0), out[1] = s(1), out[2] = s(2);
  };
  r.phi = [](const double* state, const double* goal, double* out) {
    const Eigen::Vector3d w = skills::se2_from_frame(Eigen::Vector3d(state[0], state[1], state[2]), Eigen::Vector3d(goal[0], goal[1], goal[2]));
    out[0] = w(0), out[1] = w(1), out[2] = w(2);
  };
  r.execution = "body_twist";  // moves like pull: the hand on top gives the box its twist
  skills::TrainingEntry tiny;
  tiny.state_nodes = 21, tiny.action_nodes = 3, tiny.iterations = 3, tiny.backups = 1;
  tiny.eps_v = tiny.eps_a = 1e-2, tiny.rmax_v = tiny.rmax_a = 10, tiny.sweeps = 3, tiny.top_k = 4;
  tiny.horizon = 300, tiny.validation_starts = 32, tiny.eval_starts = 64;
  r.training["tiny"] = tiny;
  return r;
}

const char* kDomain = R"((define (domain slide-test)
  (:requirements :strips :typing)
  (:types box - object)
  (:predicates (Free ?o - box) (Slid ?o - box))
  (:action slide
    :parameters (?o - box)
    :precondition (and (Free ?o))
    :effect (and (Slid ?o) (not (Free ?o)))))
)";

const char* kProblem = R"((define (problem slide-once)
  (:domain slide-test)
  (:objects o - box)
  (:init (Free o))
  (:goal (Slid o)))
)";

const char* kGeometry = R"({
  "domain": "slide-test",
  "has_tool": false,
  "scene": {"table_x": [0.2, 0.8], "table_y": [-0.35, 0.35], "table_z": 0.0, "object_size": [0.1, 0.1, 0.1]},
  "initial": {"object": [0.5, 0.0, 0.05, 0.0, 0.0, 0.0], "end_effector": [0.5, 0.0, 0.1, 0.0, 0.0, 0.0]},
  "workspace": {
    "object": {"lo": [0.2, -0.35, 0.0, "-pi", "-pi", "-pi"], "hi": [0.8, 0.35, 0.5, "pi", "pi", "pi"]},
    "end_effector": {"lo": [0.0, -0.6, 0.0, "-pi", "-pi", "-pi"], "hi": [1.0, 0.6, 0.8, "pi", "pi", "pi"]}
  },
  "success_error": 0.05,
  "operators": {
    "slide": {"kind": "planar", "skill": "slide",
              "vars": {"x": {"range": [0.3, 0.7]}, "y": {"range": [-0.2, 0.2]}, "yaw": {"range": ["-pi", "pi"]}},
              "constraints": ["on_table"]}
  }
})";

void write(const std::filesystem::path& p, const char* text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("a skill registered by a test is trained, stored, loaded and planned with", "[planner][new_skill][slow]") {
  skills::register_skill(slide_record());
  REQUIRE_THROWS_WITH(skills::register_skill(slide_record()), Catch::Contains("'slide' is already registered"));
  test::TempDir dir;
  const std::filesystem::path store = dir.path() / "store", domain = dir.path() / "slide-test";
  std::filesystem::create_directories(store);
  std::filesystem::create_directories(domain);

  trainer::TrainRequest req;
  req.profile = "tiny";
  req.seed = 3;
  const auto trained = trainer::train_skills({"slide"}, store, req);
  REQUIRE(trained.size() == 1);
  REQUIRE(trained[0].saved);
  // A profile the record does not list is an error, not someone else's settings.
  req.profile = "quick";
  REQUIRE_THROWS_WITH(trainer::resolve_profile("slide", req), Catch::Contains("slide") && Catch::Contains("quick"));

  write(domain / "domain.pddl", kDomain);
  write(domain / "problem.pddl", kProblem);
  write(domain / "geometry.json", kGeometry);
  const planner::PlanningDomain d = planner::load_planning_domain(domain);
  REQUIRE(planner::required_skills(d.geometry) == std::vector<std::string>{"slide"});
  const planner::SkillLibrary lib = planner::load_skill_library(store, {"slide"});

  planner::PlanQuery q;
  q.initial = d.geometry.initial;
  q.target.value = d.geometry.initial;
  q.target.value(planner::kOx) = 0.6, q.target.value(planner::kOy) = 0.1, q.target.value(planner::kOyaw) = 0.5;
  q.target.scored = {planner::kOx, planner::kOy, planner::kOyaw};
  q.symbolic_init = d.task.init;
  q.seed = 5;
  const planner::PlanResult r = planner::plan(d, lib, q);
  REQUIRE_FALSE(r.solutions.empty());
  const planner::Solution& best = r.solutions.front();
  CHECK(best.actions == std::vector<std::string>{"slide"});
  CHECK(best.evaluation.skills == std::vector<std::string>{"slide"});
  // The subgoal is a free choice of the one step: CEM-MD puts it on the target (the value term is
  // at its maximum there too, the skill state being the start relative to it).
  CHECK(best.evaluation.final_error < d.geometry.success_error);

  // Executed in MuJoCo: the planar kind's model asks for the skill's contact, the record's mapping
  // (body_twist) makes it and runs the stored policy. A tiny policy need not reach the target; the
  // step must run to its end without a fault.
  std::map<std::string, policy::SkillModel> models;
  models.emplace("slide", policy::load_skill_model(store, "slide"));
  planner::ExecuteConfig ec;
  ec.horizon_s = 5.0;
  const planner::ExecutionResult ex = planner::execute_plan(d, lib, models, q, best, ec);
  REQUIRE(ex.steps.size() == 1);
  CHECK(ex.steps[0].skill == "slide");
  CHECK(ex.failure.empty());
  CHECK(std::isfinite(ex.steps[0].residual));
  CHECK(ex.sim_s > 0.0);
}
