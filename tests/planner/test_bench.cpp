// The planner benchmark of issue 4 (hidden: run with `test_planner_bench "[.bench]"`): 10 seeded random
// targets per domain, LSP with CEM-MD on the synthetic skill library (or, with LSP_BENCH_STORE set, on
// the trained models in that store directory). Asserts the paper's skeleton families and final errors;
// reports time to first solution (never asserted: tests do not depend on timing).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <map>
#include <random>
#include <set>

#include "planner/core/planner.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "-") + x;
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1.0 : v[v.size() / 2];
}

}  // namespace

TEST_CASE("planner benchmark: families, final error, time to first solution", "[.bench]") {
  const char* store = std::getenv("LSP_BENCH_STORE");
  const SkillLibrary lib = store ? load_skill_library(store, {"pick", "pivot", "place", "pull", "push"}) : test::synthetic_library();
  // Paper Table II, CEM-MD final errors; Sec. V-C skeleton families.
  const std::map<std::string, double> paper_error{{"npm", 0.02}, {"ppm", 0.05}, {"pm", 0.03}};
  const std::map<std::string, std::set<std::string>> families{
      {"npm", {"push_wall-pivot-pull_center", "pull_wall-pivot-pull_center"}},
      {"ppm", {"push_edge-pick_edge", "pull_edge-pick_edge", "push_wall-pivot-pull_center-pick_center",
               "pull_wall-pivot-pull_center-pick_center"}},
      {"pm", {"pick_tool-place_toolmove-pull_tool-place_tool-pick_object"}}};
  for (const auto& [name, fam] : families) {
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    std::mt19937_64 rng(1000);
    std::vector<double> first, cpu, err;
    std::set<std::string> found;
    for (int i = 0; i < 10; ++i) {
      PlanQuery q;
      q.initial = d.geometry.initial;
      q.target = test::random_target(d.geometry, rng, i % 2 == 0);
      q.symbolic_init = d.task.init;
      q.seed = static_cast<std::uint64_t>(i);
      const std::clock_t c0 = std::clock();
      const PlanResult r = plan(d, lib, q);
      cpu.push_back(1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
      REQUIRE_FALSE(r.solutions.empty());
      first.push_back(r.stats.first_solution_ms);
      err.push_back(r.solutions[0].evaluation.final_error);
      for (const auto& s : r.solutions) {
        CHECK(fam.count(join(s.actions)) == 1);
        found.insert(join(s.actions));
      }
      CHECK(r.solutions[0].evaluation.final_error <= paper_error.at(name));
    }
    CHECK(found == fam);
    WARN(name << ": first solution median " << median(first) << " ms (max " << *std::max_element(first.begin(), first.end())
              << "), CPU per plan median " << median(cpu) << " ms, final error median " << median(err) << " (max "
              << *std::max_element(err.begin(), err.end()) << ")");
  }
}
