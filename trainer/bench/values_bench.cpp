// `lsp-bench values`: is each stored V the skill's discounted return (paper Eq. 14) in reward units?
// Per skill, a reference value at random states: exact value iteration on a lattice the dynamics map
// onto itself (bench/lattice_dp.hpp) where that lattice fits in --max-lattice states (pull, pivot),
// else long Monte-Carlo returns of the stored policy itself (push, pick). Reported against the
// reference: correlation, mean and max |V - reference| as fractions of the reference's range, the
// least-squares slope d reference / d V (1 when V is in reward units and not truncated), the value
// prediction of V on consecutive state pairs judged by the reference, and the success of the stored
// policy and (lattice DP) of the DP-greedy policy from the same states. Where the state has a categorical
// axis (push's contact face), whether V orders its values as the policy's returns do.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/policy/rollout.hpp"
#include "common/policy/skill_model.hpp"
#include "common/report/bench_report.hpp"
#include "common/skills/skill.hpp"
#include "trainer/bench/commands.hpp"
#include "trainer/bench/lattice_dp.hpp"
#include "trainer/bench/value_check.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/profiles.hpp"

namespace lsp::trainer {
namespace {

using report::fixed;

struct ValuesConfig {
  std::string store;
  std::vector<std::string> skills = {"pull", "pivot", "push", "pick"};
  int states = 2000;
  int mc_steps = 800;
  int horizon = 0;
  std::int64_t max_lattice = 20000000;
  int fixed_nodes = 101;
  std::uint64_t seed = 1;
  int threads = 2;
  std::string csv;
};

void run(const ValuesConfig& cfg) {
  omp_set_num_threads(cfg.threads);
  report::Table t;
  t.columns = {"skill", "reference", "states", "corr", "mean_abs_err_frac", "max_abs_err_frac", "slope", "vp_vs_reference", "success_policy",
               "success_reference", "category_order", "category_best", "seconds"};
  for (const std::string& name : cfg.skills) {
    const auto t0 = std::chrono::steady_clock::now();
    const policy::SkillModel m = policy::load_skill_model(cfg.store, name);
    policy::RolloutConfig success_rollout;
    success_rollout.steps = cfg.horizon > 0 ? cfg.horizon : eval_config_from_json(m.metadata.value("evaluation", nlohmann::json()), {}).rollout.steps;
    bench::ValueCheckConfig vc;
    vc.states = cfg.states;
    vc.mc_steps = cfg.mc_steps;
    vc.max_lattice = cfg.max_lattice;
    vc.fixed_nodes = cfg.fixed_nodes;
    vc.seed = cfg.seed;
    vc.success_rollout = success_rollout;
    const bench::ValueCheck r = bench::check_values(m, vc);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    spdlog::info("{}: {} at {} states: corr {:.5f}, mean err {:.4f}, max err {:.4f} of the range, slope {:.4f} ({:.1f} s)", name, r.reference,
                 r.states, r.corr, r.mean_abs_err_frac, r.max_abs_err_frac, r.slope, seconds);
    t.add_row({name, r.reference, std::to_string(r.states), fixed(r.corr, 5), fixed(r.mean_abs_err_frac, 4), fixed(r.max_abs_err_frac, 4),
               fixed(r.slope, 4), fixed(r.vp_vs_reference, 3), fixed(r.success_policy, 3), fixed(r.success_reference, 3), fixed(r.category_order, 3), fixed(r.category_best, 3), fixed(seconds, 1)});
  }
  std::cout << "\nStored V against a reference value (store " << cfg.store << "; " << cfg.states << " random states, seed " << cfg.seed
            << "; errors as fractions of the reference's range)\n\n";
  report::print_markdown(t, std::cout);
  if (!cfg.csv.empty()) report::write_csv(t, cfg.csv);
}

}  // namespace

void add_values_bench(CLI::App& app) {
  auto cfg = std::make_shared<ValuesConfig>();
  CLI::App* sub = app.add_subcommand(
      "values",
      "Stored V against a reference: exact lattice value iteration where the lattice fits (pull, pivot), else Monte-Carlo returns of the "
      "stored policy (push, pick); columns corr, mean/max |V - ref| over the reference's range, slope d ref / d V, value prediction "
      "against the reference, success of the policy and of the DP-greedy policy");
  sub->add_option("--store", cfg->store, "model store directory with the trained skills")->required();
  sub->add_option("--skills", cfg->skills, "skills to check (default: pull pivot push pick)")->check(CLI::IsMember(skills::skill_names()));
  sub->add_option("--states", cfg->states, "random states compared, [2, 1e7] (default: 2000)")->check(CLI::Range(2, 10000000));
  sub->add_option("--mc-steps", cfg->mc_steps,
                  "steps of the Monte-Carlo returns, [1, 1e7]; the truncated tail is at most gamma^T max|r| / (1 - gamma) (default: 800)")
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--horizon", cfg->horizon, "steps of the success rollouts, [1, 1e7] (default: the model's evaluation horizon)")
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--max-lattice", cfg->max_lattice, "largest lattice (states) for exact value iteration, [1, 1e9] (default: 2e7)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1000000000}));
  sub->add_option("--fixed-nodes", cfg->fixed_nodes, "lattice nodes of an axis no action moves (the pivot goal), [2, 100000] (default: 101)")
      ->check(CLI::Range(2, 100000));
  sub->add_option("--seed", cfg->seed, "seed of the random states (default: 1)");
  sub->add_option("--threads", cfg->threads, "OpenMP threads, [1, 256] (default: 2)")->check(CLI::Range(1, 256));
  sub->add_option("--csv", cfg->csv, "write the table as CSV");
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::trainer
