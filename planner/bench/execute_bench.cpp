// `lsp-plan-bench execute`: plans executed in MuJoCo. Random targets per domain (the planners
// benchmark's generator and seeds), each planned once, then executed closed-loop under every condition
// (nominal, friction x0.7, friction x1.3, one push on the object, observation noise) with replanning
// off and on. Rows go to one CSV per domain as they finish, so an interrupted run resumes where it
// stopped; the summary per (domain, condition, replanning) is printed as markdown or CSV.
//
// An execution with replanning on that replanned nothing is also the execution with it off (the
// simulation and its perturbations are deterministic for a seed), so it is run once and recorded for
// both.
#include <time.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/base/angles.hpp"
#include "common/report/bench_report.hpp"
#include "planner/bench/bench_planning.hpp"
#include "planner/bench/benchmark_data.hpp"
#include "planner/bench/commands.hpp"
#include "planner/core/planner.hpp"
#include "planner/execution/execute_request.hpp"
#include "planner/execution/plan_execution.hpp"
#include "planner/execution/scene_from_geometry.hpp"

namespace lsp::planner {
namespace {

using report::fixed;
using report::kNaN;

constexpr double kGravity = 9.81;

struct ExecuteBenchConfig {
  std::filesystem::path store = bench::default_store_dir();
  std::filesystem::path domains = bench::default_domains_dir();
  std::string train_profile = "quick";
  std::vector<std::string> domain_list = bench::domain_names();
  std::vector<std::string> conditions;
  int targets = 30;
  int max_iterations = 100;
  int replans = 2;
  std::uint64_t seed = 1;
  double friction_low = 0.7, friction_high = 1.3;
  double push_weights = 0.7, push_duration_s = 0.2, push_from_s = 1.0, push_to_s = 4.0;
  double noise = 0.003;
  double horizon_s = 20.0;
  std::string format = "md";
  std::filesystem::path rows_dir = "out/execute_bench";
  /// Where each missed execution is written whole (steps, replans, trajectory) as JSON; empty: not.
  std::filesystem::path failures_dir;
};

const std::vector<std::string>& condition_names() {
  static const std::vector<std::string> c = {"nominal", "friction_low", "friction_high", "disturbance", "noise"};
  return c;
}

const std::vector<std::string>& row_columns() {
  static const std::vector<std::string> c = {"domain", "target", "condition", "replanning", "planned", "success", "final_error",
                                             "replans", "sim_s", "wall_ms", "cpu_ms", "failure", "skeleton"};
  return c;
}

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// The perturbation of one condition for target i: seeded by (seed, i), the same with replanning off and on.
sim::Perturbation perturbation_for(const ExecuteBenchConfig& cfg, const std::string& condition, double object_mass_kg, int i) {
  sim::Perturbation p;
  p.seed = cfg.seed * 1000003u + static_cast<std::uint64_t>(i);
  if (condition == "friction_low") p.friction_scale = cfg.friction_low;
  if (condition == "friction_high") p.friction_scale = cfg.friction_high;
  if (condition == "noise") p.observation_noise = cfg.noise;
  if (condition == "disturbance") {
    std::mt19937_64 rng(p.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double dir = 2.0 * kPi * u(rng);
    const double f = cfg.push_weights * object_mass_kg * kGravity;
    p.push_force_n << f * std::cos(dir), f * std::sin(dir), 0.0;
    p.push_start_s = cfg.push_from_s + (cfg.push_to_s - cfg.push_from_s) * u(rng);
    p.push_duration_s = cfg.push_duration_s;
  }
  return p;
}

std::string key(const std::string& target, const std::string& condition, const std::string& replanning) {
  return target + "/" + condition + "/" + replanning;
}

// The rows of one domain so far (resuming) and where they are kept.
struct DomainRows {
  std::filesystem::path file;
  report::Table table;
  std::set<std::string> done;

  explicit DomainRows(std::filesystem::path f) : file(std::move(f)) {
    table.columns = row_columns();
    if (!std::filesystem::exists(file)) return;
    const report::Table old = report::read_csv(file);
    if (old.columns != table.columns)
      throw std::runtime_error(file.string() + ": its columns are not the ones this benchmark writes; move it away to start afresh");
    for (const auto& r : old.rows) add(r, false);
  }
  void add(const std::vector<std::string>& row, bool save) {
    table.add_row(row);
    done.insert(key(row[1], row[2], row[3]));
    if (save) report::write_csv(table, file);
  }
  bool has(int target, const std::string& condition, bool replanning) const {
    return done.count(key(std::to_string(target), condition, replanning ? "on" : "off")) > 0;
  }
};

std::vector<std::string> row_of(const std::string& domain, int target, const std::string& condition, bool replanning, const Solution* plan,
                                const ExecutionResult* r, double cpu_ms) {
  if (!plan) return {domain, std::to_string(target), condition, replanning ? "on" : "off", "0", "0", "NA", "NA", "NA", "NA", "NA", "no plan", ""};
  return {domain,
          std::to_string(target),
          condition,
          replanning ? "on" : "off",
          "1",
          r->success ? "1" : "0",
          fixed(r->final_error, 6),
          std::to_string(r->replans.size()),
          fixed(r->sim_s, 3),
          fixed(r->wall_ms, 1),
          fixed(cpu_ms, 1),
          r->failure,
          bench::join_actions(plan->actions)};
}

void run_domain(const ExecuteBenchConfig& cfg, const PlanningDomain& d, const SkillLibrary& library,
                const std::map<std::string, policy::SkillModel>& models, DomainRows& rows) {
  const double mass = scene_spec(d.geometry).physics.object_mass_kg;
  const bench::TargetRanges ranges = bench::load_benchmarks(cfg.domains / d.name).targets;
  std::mt19937_64 rng(cfg.seed);
  const auto t0 = std::chrono::steady_clock::now();
  int done_now = 0, total_now = 0;
  for (int i = 0; i < cfg.targets; ++i)
    for (const auto& c : cfg.conditions)
      for (bool on : {true, false}) total_now += !rows.has(i, c, on);
  for (int i = 0; i < cfg.targets; ++i) {
    // The planners benchmark's targets: a "variant" domain (PPM) alternates flat and flipped ones.
    const Target target = bench::random_target(ranges, d.geometry, rng, i % 2 == 0);
    bool missing = false;
    for (const auto& c : cfg.conditions)
      for (bool on : {true, false}) missing = missing || !rows.has(i, c, on);
    if (!missing) continue;
    PlanQuery q;
    q.initial = d.geometry.initial;
    q.target = target;
    q.symbolic_init = d.task.init;
    q.seed = cfg.seed * 1000003u + static_cast<std::uint64_t>(i);
    q.max_iterations = cfg.max_iterations;
    q.solutions = 1;
    PlannerConfig pc;
    pc.threads = 1;
    const PlanResult planned = plan(d, library, q, pc);
    const Solution* sol = planned.solutions.empty() ? nullptr : &planned.solutions.front();
    for (const auto& c : cfg.conditions) {
      for (bool on : {true, false}) {
        if (rows.has(i, c, on)) continue;
        if (!sol) {
          rows.add(row_of(d.name, i, c, on, nullptr, nullptr, 0.0), true);
          ++done_now;
          continue;
        }
        ExecuteConfig ec;
        ec.perturbation = perturbation_for(cfg, c, mass, i);
        ec.max_replans = on ? cfg.replans : 0;
        ec.horizon_s = cfg.horizon_s;
        ec.planner = pc;
        const double cpu0 = process_cpu_ms();
        const ExecutionResult r = execute_plan(d, library, models, q, *sol, ec);
        const double cpu = process_cpu_ms() - cpu0;
        rows.add(row_of(d.name, i, c, on, sol, &r, cpu), true);
        ++done_now;
        if (!r.success && !cfg.failures_dir.empty()) {
          std::filesystem::create_directories(cfg.failures_dir);
          nlohmann::json j = execution_to_json(r, d.geometry);
          j["target"] = std::vector<double>(target.value.data(), target.value.data() + target.value.size());
          j["push_force"] = {ec.perturbation.push_force_n(0), ec.perturbation.push_force_n(1), ec.perturbation.push_force_n(2)};
          j["push_start"] = ec.perturbation.push_start_s;
          j["skeleton"] = sol->actions;
          std::ofstream(cfg.failures_dir / (d.name + "-" + std::to_string(i) + "-" + c + (on ? "-replanning" : "") + ".json")) << j.dump(1) << "\n";
        }
        // Nothing replanned: the run with replanning off is this one.
        if (on && r.replans.empty() && !rows.has(i, c, false)) {
          rows.add(row_of(d.name, i, c, false, sol, &r, cpu), true);
          ++done_now;
        }
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        spdlog::info("{} target {} {} replanning {}: {} error {:.4f}, {} replans, {:.1f} s simulated in {:.0f} ms CPU [{}/{}, ETA {:.0f} s]", d.name, i, c,
                     on ? "on" : "off", r.success ? "reached" : "missed", r.final_error, r.replans.size(), r.sim_s, cpu, done_now, total_now,
                     done_now > 0 ? el / done_now * (total_now - done_now) : 0.0);
        if (on && r.replans.empty()) break;  // the off row was recorded with it
      }
    }
  }
}

double number_or_nan(const std::string& s) { return s == "NA" || s.empty() ? kNaN : std::stod(s); }

report::Table summary(const ExecuteBenchConfig& cfg, const std::map<std::string, DomainRows>& all) {
  report::Table t;
  t.columns = {"domain", "condition", "replanning", "targets", "executed_success", "final_error_median", "replans_mean", "sim_s_per_plan",
               "wall_ms_per_plan", "cpu_ms_per_plan"};
  for (const auto& dn : cfg.domain_list) {
    const DomainRows& rows = all.at(dn);
    for (const auto& c : cfg.conditions) {
      for (const std::string on : {"off", "on"}) {
        int n = 0, ok = 0;
        std::vector<double> err, rep, sim, wall, cpu;
        for (const auto& r : rows.table.rows) {
          if (r[2] != c || r[3] != on || std::stoi(r[1]) >= cfg.targets) continue;
          ++n;
          ok += r[5] == "1";
          if (r[4] != "1") continue;
          err.push_back(number_or_nan(r[6]));
          rep.push_back(number_or_nan(r[7]));
          sim.push_back(number_or_nan(r[8]));
          wall.push_back(number_or_nan(r[9]));
          cpu.push_back(number_or_nan(r[10]));
        }
        t.add_row({dn, c, on, std::to_string(n), n ? fixed(static_cast<double>(ok) / n, 3) : "NA", fixed(report::median(err), 4),
                   fixed(report::mean_std(rep).mean, 2), fixed(report::mean_std(sim).mean, 1), fixed(report::mean_std(wall).mean, 0),
                   fixed(report::mean_std(cpu).mean, 0)});
      }
    }
  }
  return t;
}

void run(ExecuteBenchConfig cfg) {
  if (cfg.conditions.empty()) cfg.conditions = condition_names();
  std::vector<PlanningDomain> domains;
  for (const auto& name : cfg.domain_list) domains.push_back(load_planning_domain(cfg.domains / name));
  const std::vector<std::string> skills = bench::skills_for(domains);
  bench::ensure_store(cfg.store, skills, cfg.train_profile, cfg.seed);
  const SkillLibrary library = load_skill_library(cfg.store, skills);
  std::map<std::string, policy::SkillModel> models;
  for (const auto& s : skills) models.emplace(s, policy::load_skill_model(cfg.store, s));
  std::filesystem::create_directories(cfg.rows_dir);
  std::map<std::string, DomainRows> rows;
  for (const auto& d : domains) {
    auto it = rows.emplace(d.name, DomainRows(cfg.rows_dir / (d.name + ".csv"))).first;
    run_domain(cfg, d, library, models, it->second);
  }
  const report::Table t = summary(cfg, rows);
  if (cfg.format == "csv") {
    for (const auto& r : std::vector<std::vector<std::string>>{t.columns}) std::cout << report::csv_line(r);
    for (const auto& r : t.rows) std::cout << report::csv_line(r);
    return;
  }
  std::cout << "\nPlans executed in MuJoCo, " << cfg.targets << " random targets per domain (executed_success: final error under the "
            << "domain's success_error; a target without a plan counts as a failure; final error median, replans, simulated time, wall "
            << "and CPU time per plan over the planned targets; replanning on: up to " << cfg.replans << " replans)\n\n";
  report::print_markdown(t, std::cout);
}

}  // namespace

void add_execute_bench(CLI::App& app) {
  auto cfg = std::make_shared<ExecuteBenchConfig>();
  CLI::App* sub = app.add_subcommand(
      "execute",
      "Plans executed in MuJoCo: random targets per domain (the planners benchmark's), each planned once and executed closed-loop under "
      "the conditions nominal, friction_low, friction_high, disturbance (one push on the object) and noise (observed poses), with "
      "replanning off and on: executed success, final error median, replans, simulated s and wall / CPU ms per plan. Resumable: rows are "
      "kept per domain in --rows-dir and rows already there are not run again");
  sub->add_option("--store", cfg->store, "model store with the domains' skills (missing ones are trained with --train-profile) (default: models/store)");
  sub->add_option("--domains", cfg->domains, "directory of the domain folders (default: models/domains)");
  sub->add_option("--domain", cfg->domain_list, "domains to run (default: npm ppm pm)")->check(CLI::IsMember(bench::domain_names()));
  sub->add_option("--train-profile", cfg->train_profile, "TTPI profile for skills missing from the store: quick, paper, tiny (default: quick)")
      ->check(CLI::IsMember({"quick", "paper", "tiny"}));
  sub->add_option("--targets", cfg->targets, "random targets per domain, [1, 10000] (default: 30)")->check(CLI::Range(1, 10000));
  sub->add_option("--condition", cfg->conditions, "conditions to run (default: all: nominal friction_low friction_high disturbance noise)")
      ->check(CLI::IsMember(condition_names()));
  sub->add_option("--max-iterations", cfg->max_iterations, "MCTS iterations of each plan and replan, [1, 1e6] (default: 100)")->check(CLI::Range(1, 1000000));
  sub->add_option("--replans", cfg->replans, "new plans adopted at most with replanning on (attempts that find none do not count), [1, 20] (default: 2, as the demo)")->check(CLI::Range(1, 20));
  sub->add_option("--seed", cfg->seed, "seed of the targets, the plans and the perturbations (default: 1)");
  sub->add_option("--friction-low", cfg->friction_low, "friction_low: every contact friction times this, (0, 1] (default: 0.7)")->check(CLI::Range(1e-3, 1.0));
  sub->add_option("--friction-high", cfg->friction_high, "friction_high: every contact friction times this, [1, 10] (default: 1.3)")->check(CLI::Range(1.0, 10.0));
  sub->add_option("--push-weights", cfg->push_weights,
                  "disturbance: a horizontal push on the object of this many times its weight, in a random direction, [0, 10] (default: 0.7)")
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--push-duration", cfg->push_duration_s, "disturbance: for this long, s, (0, 5] (default: 0.2)")->check(CLI::Range(1e-3, 5.0));
  sub->add_option("--push-from", cfg->push_from_s, "disturbance: starting at a random execution time from this, s, [0, 100] (default: 1)")
      ->check(CLI::Range(0.0, 100.0));
  sub->add_option("--push-to", cfg->push_to_s, "... to this, s, [0, 100] (default: 4)")->check(CLI::Range(0.0, 100.0));
  sub->add_option("--noise", cfg->noise, "noise: std. dev. of the Gaussian noise on observed positions (m) and angles (rad), [0, 0.1] (default: 0.003)")
      ->check(CLI::Range(0.0, 0.1));
  sub->add_option("--horizon", cfg->horizon_s, "longest a skill segment may run, simulated s, (0, 600] (default: 20)")->check(CLI::Range(1e-3, 600.0));
  sub->add_option("--format", cfg->format, "summary on stdout: md or csv (columns domain, condition, replanning, targets, executed_success, "
                                           "final_error_median, replans_mean, sim_s_per_plan, wall_ms_per_plan, cpu_ms_per_plan) (default: md)")
      ->check(CLI::IsMember({"md", "csv"}));
  sub->add_option("--rows-dir", cfg->rows_dir,
                  "where the raw rows are kept, one CSV per domain (domain, target, condition, replanning, planned, success, final_error, replans, "
                  "sim_s, wall_ms, cpu_ms, failure, skeleton); existing rows are not run again (default: out/execute_bench)");
  sub->add_option("--failures-dir", cfg->failures_dir,
                  "write every missed execution whole (per-step results, replans, trajectory samples, the push) as DOMAIN-TARGET-CONDITION[-replanning].json here");
  sub->callback([cfg] {
    if (cfg->push_to_s < cfg->push_from_s) throw CLI::ValidationError("--push-to", "must be >= --push-from");
    run(*cfg);
  });
}

}  // namespace lsp::planner
