// LSP and STAP on the three paper domains with the synthetic skill library.

#include <catch2/catch.hpp>

#include <chrono>
#include <map>
#include <random>
#include <set>
#include <string>

#include "planner/core/planner.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "-") + x;
  return s;
}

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
      const Target t = test::random_target(d.geometry, rng, trial % 2 == 0);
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
      WARN(name << " trial " << trial << ": best " << join(r.solutions[0].actions) << " err " << r.solutions[0].evaluation.final_error
                << " first " << r.stats.first_solution_ms << " ms total " << ms << " ms calls " << r.stats.optimizer_calls);
    }
  }
}
