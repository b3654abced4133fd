// The planner benchmark (hidden: run with `test_planner_bench "[.bench]"`): 10 seeded random
// targets per domain, LSP with CEM-MD on the synthetic skill library (or, with LSP_BENCH_STORE set, on
// the trained models in that store directory). Asserts the paper's skeleton families and final errors;
// reports time to first solution (never asserted: tests do not depend on timing).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include <spdlog/spdlog.h>

#include "planner/core/planner.hpp"
#include "planner_fixtures.hpp"
#include "tests/temp_dir.hpp"

using namespace lsp::planner;

namespace {

using test::join;

// Quantile by the nearest-rank rule (q = 0.5: the upper median of an even count, as before).
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return -1.0;
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}
double median(const std::vector<double>& v) { return quantile(v, 0.5); }

}  // namespace

TEST_CASE("planner benchmark: families, final error, time to first solution", "[.bench]") {
  const char* store = std::getenv("LSP_BENCH_STORE");
  // LSP_BENCH_LOG=debug shows each skeleton's optimisation (generations, error, time).
  if (const char* lvl = std::getenv("LSP_BENCH_LOG")) spdlog::set_level(spdlog::level::from_str(lvl));
  if (store && !*store) store = nullptr;
  const SkillLibrary lib = store ? load_skill_library(store, {"pick", "pivot", "place", "pull", "push"}) : test::synthetic_library();
  // Paper Table II, CEM-MD final errors; Sec. V-C skeleton families.
  const std::map<std::string, double> paper_error{{"npm", 0.02}, {"ppm", 0.05}, {"pm", 0.03}};
  const std::map<std::string, std::set<std::string>> families{
      {"npm", {"push_wall-pivot-pull_center", "pull_wall-pivot-pull_center"}},
      {"ppm", {"push_edge-pick_edge", "pull_edge-pick_edge", "push_wall-pivot-pull_center-pick_center",
               "pull_wall-pivot-pull_center-pick_center"}},
      {"pm", {"pick_tool-place_toolmove-pull_tool-place_tool-pick_object"}}};
  // LSP_BENCH_DOMAINS=ppm,pm and LSP_BENCH_TARGETS=N narrow the run (profiling); the checks then
  // cover what ran.
  const char* only = std::getenv("LSP_BENCH_DOMAINS");
  const char* targets_env = std::getenv("LSP_BENCH_TARGETS");
  const int targets = targets_env && *targets_env ? std::max(1, std::atoi(targets_env)) : 10;
  // LSP_BENCH_SOLUTIONS=N asks for N solutions per plan (default 5); LSP_BENCH_OPTIONS='{...}' overrides
  // optimiser fields (make_optimizer), e.g. the CEM-MD convergence phase.
  const char* solutions_env = std::getenv("LSP_BENCH_SOLUTIONS");
  const char* options_env = std::getenv("LSP_BENCH_OPTIONS");
  PlannerConfig config;
  if (options_env && *options_env) config.optimizer_options = nlohmann::json::parse(options_env);
  for (const auto& [name, fam] : families) {
    if (only && *only && ("," + std::string(only) + ",").find("," + name + ",") == std::string::npos) continue;
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    std::mt19937_64 rng(1000);
    std::vector<double> first, first_cpu, cpu, err, all_err;
    std::set<std::string> found;
    for (int i = 0; i < targets; ++i) {
      PlanQuery q;
      q.initial = d.geometry.initial;
      q.target = test::random_target(d, rng, i % 2 == 0);
      q.symbolic_init = d.task.init;
      q.seed = static_cast<std::uint64_t>(i);
      if (solutions_env && *solutions_env) q.solutions = std::max(1, std::atoi(solutions_env));
      const std::clock_t c0 = std::clock();
      const PlanResult r = plan(d, lib, q, config);
      cpu.push_back(1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
      REQUIRE_FALSE(r.solutions.empty());
      first.push_back(r.stats.first_solution_ms);
      first_cpu.push_back(r.stats.first_solution_cpu_ms);
      err.push_back(r.solutions[0].evaluation.final_error);
      for (const auto& s : r.solutions) all_err.push_back(s.evaluation.final_error);
      for (const auto& s : r.solutions) {
        CHECK(fam.count(join(s.actions)) == 1);
        found.insert(join(s.actions));
      }
      CHECK(r.solutions[0].evaluation.final_error <= paper_error.at(name));
    }
    if (targets == 10) CHECK(found == fam);
    WARN(name << ": first solution median " << median(first) << " ms (p90 " << quantile(first, 0.9) << ", max "
              << *std::max_element(first.begin(), first.end()) << "); its thread CPU median " << median(first_cpu) << " ms (p90 "
              << quantile(first_cpu, 0.9) << "); CPU per plan median " << median(cpu) << " ms (p90 " << quantile(cpu, 0.9)
              << "); best solution's final error median " << median(err) << " (max " << *std::max_element(err.begin(), err.end())
              << "), every solution's max " << *std::max_element(all_err.begin(), all_err.end()));
  }
}

TEST_CASE("benchmark targets come from each domain's benchmarks.json", "[planner][bench_data]") {
  for (const char* name : {"npm", "ppm", "pm"}) {
    const PlanningDomain d = load_planning_domain(test::domains_dir() + "/" + name);
    const bench::BenchmarkData data = bench::load_benchmarks(test::domains_dir() + "/" + name);
    CHECK_FALSE(data.optimizers_skeleton.empty());
    std::mt19937_64 rng(7);
    for (int i = 0; i < 20; ++i) {
      const Target t = bench::random_target(data.targets, d.geometry, rng, i % 2 == 0);
      CHECK(t.value(kOx) >= data.targets.x_m[0]);
      CHECK(t.value(kOx) <= data.targets.x_m[1]);
      CHECK(t.value(kOyaw) >= data.targets.yaw_rad[0]);
      CHECK(t.value(kOyaw) <= data.targets.yaw_rad[1]);
      const bool flat = t.value(kOroll) == 0.0 && t.value(kOpitch) == 0.0;
      if (data.targets.flip == bench::TargetRanges::Flip::never) CHECK(flat);
      if (data.targets.flip == bench::TargetRanges::Flip::always) CHECK_FALSE(flat);
      if (data.targets.flip == bench::TargetRanges::Flip::variant) CHECK(flat == (i % 2 != 0));
    }
  }
  lsp::test::TempDir dir;
  std::ofstream(dir / "benchmarks.json")
      << R"({"optimizers_skeleton": ["a"], "random_targets": {"x_m": [0, 1], "y_m": [0, 1], "z_m": "resting", "yaw_rad": ["-pi", "pi"], "flip": "sometimes"}})";
  REQUIRE_THROWS_WITH(bench::load_benchmarks(dir.path()),
                      Catch::Contains("benchmarks.json") && Catch::Contains("random_targets.flip") && Catch::Contains("always, never, variant"));
  std::ofstream(dir / "benchmarks.json")
      << R"({"optimizers_skeleton": ["a"], "random_targets": {"x_m": [1, 0], "y_m": [0, 1], "z_m": "resting", "yaw_rad": [0, 1], "flip": "never"}})";
  REQUIRE_THROWS_WITH(bench::load_benchmarks(dir.path()), Catch::Contains("random_targets.x_m") && Catch::Contains("lo <= hi"));
}
