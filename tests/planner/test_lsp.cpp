// LSP and STAP on the three paper domains with the synthetic skill library.

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>

#include <unistd.h>
#include <map>
#include <random>
#include <set>
#include <string>

#include "planner/core/planner.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;

namespace {

using test::join;

PlanQuery query_for(const PlanningDomain& d, const Target& t, std::uint64_t seed) {
  PlanQuery q;
  q.initial = d.geometry.initial;
  q.target = t;
  q.symbolic_init = d.task.init;
  q.seed = seed;
  return q;
}

}  // namespace

TEST_CASE("LSP finds the paper's skeleton families on random targets", "[lsp]") {
  const auto lib = test::synthetic_library();
  const std::map<std::string, std::set<std::string>> families{
      {"npm", {"push_wall-pivot-pull_center", "pull_wall-pivot-pull_center"}},
      {"ppm", {"push_edge-pick_edge", "pull_edge-pick_edge", "push_wall-pivot-pull_center-pick_center",
               "pull_wall-pivot-pull_center-pick_center"}},
      {"pm", {"pick_tool-place_toolmove-pull_tool-place_tool-pick_object"}}};
  for (const auto& [name, fam] : families) {
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    std::mt19937_64 rng(7);
    std::set<std::string> found;
    for (int trial = 0; trial < 4; ++trial) {
      const Target t = test::random_target(d, rng, trial % 2 == 0);
      const auto t0 = std::chrono::steady_clock::now();
      const PlanResult r = plan(d, lib, query_for(d, t, 11 + trial));
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      INFO(name << " trial " << trial << ": " << r.solutions.size() << " solutions, status " << r.stats.status << ", calls "
                << r.stats.optimizer_calls << ", first " << r.stats.first_solution_ms << " ms, total " << ms << " ms");
      REQUIRE_FALSE(r.solutions.empty());
      for (const auto& s : r.solutions) {
        INFO(join(s.actions) << " error " << s.evaluation.final_error);
        CHECK(fam.count(join(s.actions)) == 1);
        CHECK(s.evaluation.final_error < d.geometry.success_error);
        found.insert(join(s.actions));
      }
      INFO(name << " trial " << trial << ": best " << join(r.solutions[0].actions) << " err " << r.solutions[0].evaluation.final_error
                << " first " << r.stats.first_solution_ms << " ms total " << ms << " ms calls " << r.stats.optimizer_calls);
    }
  }
}

TEST_CASE("the same seed gives the same plan", "[lsp]") {
  const auto lib = test::synthetic_library();
  const PlanningDomain d = load_planning_domain(test::domains_dir() + "/ppm");
  std::mt19937_64 rng(3);
  const Target t = test::random_target(d, rng, false);
  const PlanResult a = plan(d, lib, query_for(d, t, 5)), b = plan(d, lib, query_for(d, t, 5));
  REQUIRE(a.solutions.size() == b.solutions.size());
  for (std::size_t i = 0; i < a.solutions.size(); ++i) {
    CHECK(a.solutions[i].skeleton == b.solutions[i].skeleton);
    CHECK(a.solutions[i].z == b.solutions[i].z);
    CHECK(a.solutions[i].evaluation.objective == b.solutions[i].evaluation.objective);
  }
  CHECK(a.stats.iterations == b.stats.iterations);
}

TEST_CASE("STAP needs the symbolic goal and finds a feasible but not better solution", "[lsp][stap]") {
  const auto lib = test::synthetic_library();
  const PlanningDomain d = load_planning_domain(test::domains_dir() + "/npm");
  std::mt19937_64 rng(21);
  const Target t = test::random_target(d, rng);
  PlanQuery q = query_for(d, t, 1);
  q.search = "stap";
  REQUIRE_THROWS_WITH(plan(d, lib, q), Catch::Contains("symbolic_goal"));
  q.symbolic_goal = d.task.goal;
  const PlanResult stap = plan(d, lib, q);
  REQUIRE(stap.solutions.size() == 1);  // the first feasible skeleton
  const Solution& s = stap.solutions[0];
  CHECK(s.evaluation.final_error < d.geometry.success_error);
  CHECK((join(s.actions) == "push_wall-pivot-pull_center" || join(s.actions) == "pull_wall-pivot-pull_center"));
  // LSP maximises sum V_k on the same skeleton (over the same feasible subgoals); STAP minimises the
  // configuration distance instead, so its sum V_k cannot be higher beyond the optimisers' accuracy.
  // The accuracy: both runs end with final errors ~1e-4, i.e. objective differences ~lambda 1e-4 = 1e-2.
  const PlanResult lsp = plan(d, lib, query_for(d, t, 1));
  bool compared = false;
  for (const auto& l : lsp.solutions) {
    if (l.skeleton != s.skeleton) continue;
    double vl = 0, vs = 0;
    for (double v : l.evaluation.values) vl += v;
    for (double v : s.evaluation.values) vs += v;
    CHECK(vl >= vs - 1e-2);
    compared = true;
  }
  CHECK(compared);
}

TEST_CASE("a skill library loads from a store directory", "[lsp]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lsp_planner_store_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const PlanningDomain d = load_planning_domain(test::domains_dir() + "/npm");
  const std::vector<std::string> need = required_skills(d.geometry);
  CHECK(need == std::vector<std::string>{"pivot", "pull", "push"});
  for (const auto& s : need) lsp::store::save_model(lsp::store::model_path(dir, s), test::synthetic_model(s));
  const SkillLibrary lib = load_skill_library(dir, need);
  std::mt19937_64 rng(8);
  const PlanResult r = plan(d, lib, query_for(d, test::random_target(d, rng), 2));
  CHECK_FALSE(r.solutions.empty());
  REQUIRE_THROWS_WITH(load_skill_library(dir, {"pick"}), Catch::Contains("pick"));
  fs::remove_all(dir);
}

TEST_CASE("a stop request or a passed deadline ends the search as a timeout", "[lsp]") {
  const auto lib = test::synthetic_library();
  const PlanningDomain d = load_planning_domain(test::domains_dir() + "/npm");
  std::mt19937_64 rng(5);
  PlanQuery q = query_for(d, test::random_target(d, rng), 1);
  PlannerConfig c;
  c.stop = [] { return true; };
  const PlanResult r = plan(d, lib, q, c);
  CHECK(r.stats.status == "timeout");
  CHECK(r.solutions.empty());
  CHECK(r.stats.optimizer_calls == 0);
  q.deadline_ms = 1e-6;
  const PlanResult late = plan(d, lib, q);
  CHECK(late.stats.status == "timeout");
}

TEST_CASE("Without a convergence phase, pausing CEM at the first good-enough subgoals leaves the returned plans unchanged", "[lsp]") {
  const auto lib = test::synthetic_library();
  for (const std::string name : {"npm", "pm"}) {
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    std::mt19937_64 rng(3);
    const PlanQuery q = query_for(d, test::random_target(d, rng, true), 5);
    PlannerConfig paused, whole;
    paused.optimizer_options = {{"converge_population", 0}, {"converge_keep_elites", false}};
    whole.optimizer_options = paused.optimizer_options;
    whole.first_solution_error = 0.0;
    const PlanResult a = plan(d, lib, q, paused), b = plan(d, lib, q, whole);
    REQUIRE(a.solutions.size() == b.solutions.size());
    REQUIRE_FALSE(a.solutions.empty());
    for (std::size_t i = 0; i < a.solutions.size(); ++i) {
      CHECK(a.solutions[i].skeleton == b.solutions[i].skeleton);
      CHECK(a.solutions[i].z == b.solutions[i].z);
      CHECK(a.solutions[i].evaluation.objective == b.solutions[i].evaluation.objective);
    }
  }
}

TEST_CASE("converge = false returns the paused subgoals: within 0.01 of the target, never a higher objective", "[lsp]") {
  const auto lib = test::synthetic_library();
  for (const std::string name : {"npm", "ppm", "pm"}) {
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    std::mt19937_64 rng(4);
    PlanQuery q = query_for(d, test::random_target(d, rng, true), 9);
    const PlanResult converged = plan(d, lib, q);
    q.converge = false;
    const PlanResult first = plan(d, lib, q);
    // The search does not depend on the resume (it happens after it): the same skeletons (the order
    // may differ, solutions are ranked by objective).
    REQUIRE(first.solutions.size() == converged.solutions.size());
    REQUIRE_FALSE(first.solutions.empty());
    const PlannerConfig defaults;
    for (const Solution& f : first.solutions) {
      INFO(name << " " << join(f.skeleton));
      const Solution* c = nullptr;
      for (const Solution& s : converged.solutions)
        if (s.skeleton == f.skeleton) c = &s;
      REQUIRE(c != nullptr);
      // A run pauses when its best sample's final error drops below first_solution_error (a run that
      // converged before that is returned as it is, in both modes), and a resumed run keeps the best
      // sample seen, so the converged objective can only be higher or equal.
      const Evaluation& e = f.evaluation;
      CHECK((e.final_error < defaults.first_solution_error || e.objective == c->evaluation.objective));
      CHECK(e.objective <= c->evaluation.objective);
    }
  }
}
