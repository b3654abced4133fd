// `lsp-plan-bench optimizers` (paper Table II): TTGO, random shooting and CEM-MD on the subgoal program of
// one multi-skill skeleton per domain, over random initialisations (target and optimiser seed); error =
// L2 distance between the final and the target configuration (scored coordinates, m and rad), time.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "planner/core/objective.hpp"
#include "planner/core/optimizer.hpp"
#include "planner/core/planner.hpp"
#include "planner/bench/bench_planning.hpp"
#include "planner/bench/benchmark_data.hpp"
#include "common/report/bench_report.hpp"
#include "planner/bench/commands.hpp"

namespace lsp::planner {
namespace {

using report::fixed;
using report::mean_std;
using report::MeanStd;

struct OptimizersConfig {
  std::filesystem::path store = bench::default_store_dir();
  std::filesystem::path domains = bench::default_domains_dir();
  std::string train_profile = "quick";
  std::vector<std::string> domain_list = bench::domain_names();
  int inits = 10;
  std::string options = "{}";
  std::uint64_t seed = 1;
  int threads = 1;
  std::string csv, svg;
};

// Paper Table II: error mean/std, time mean/std (s); TTGO time = approximation, plus inference.
struct OptimizerPaperRow {
  double err, err_sd, time, time_sd, infer = NAN, infer_sd = NAN;
};
const std::map<std::string, std::map<std::string, OptimizerPaperRow>>& paper_optimizers() {
  static const std::map<std::string, std::map<std::string, OptimizerPaperRow>> p = {
      {"npm", {{"ttgo", {0.03, 0.00, 0.48, 0.21, 0.003, 0.00}}, {"shooting", {0.35, 0.01, 0.01, 0.00}}, {"cem-md", {0.02, 0.01, 0.06, 0.01}}}},
      {"ppm", {{"ttgo", {0.12, 0.01, 3.90, 0.22, 0.004, 0.00}}, {"shooting", {0.59, 0.01, 0.02, 0.00}}, {"cem-md", {0.05, 0.01, 0.09, 0.01}}}},
      {"pm", {{"ttgo", {0.12, 0.01, 20.28, 5.23, 0.01, 0.01}}, {"shooting", {0.75, 0.27, 0.01, 0.00}}, {"cem-md", {0.03, 0.01, 0.10, 0.01}}}}};
  return p;
}

std::string paper_cell(double m, double sd, int decimals) { return std::isfinite(m) ? fixed(MeanStd{m, sd, 1}, decimals) : "—"; }

void run(const OptimizersConfig& cfg) {
  omp_set_num_threads(cfg.threads);
  const nlohmann::json options = nlohmann::json::parse(cfg.options, nullptr, false);
  if (!options.is_object()) throw std::invalid_argument("--options = '" + cfg.options + "' is not a JSON object");
  const auto& names = planner::optimizer_names();
  for (const auto& [k, v] : options.items())
    if (std::find(names.begin(), names.end(), k) == names.end()) {
      std::string allowed;
      for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--options: unknown optimiser '" + k + "'; allowed: " + allowed);
    }
  // Table II's columns in the paper's order, then any other registered optimiser.
  std::vector<std::string> methods = {"ttgo", "shooting", "cem-md"};
  for (const auto& n : names)
    if (std::find(methods.begin(), methods.end(), n) == methods.end()) methods.push_back(n);
  std::map<std::string, std::unique_ptr<planner::Optimizer>> opt;
  for (const auto& m : methods) opt[m] = planner::make_optimizer(m, options.value(m, nlohmann::json::object()));

  std::vector<planner::PlanningDomain> domains;
  for (const auto& name : cfg.domain_list) domains.push_back(planner::load_planning_domain(cfg.domains / name));
  bench::ensure_store(cfg.store, bench::skills_for(domains), cfg.train_profile, cfg.seed);
  const planner::SkillLibrary library = planner::load_skill_library(cfg.store, bench::skills_for(domains));

  report::Table raw;
  raw.columns = {"domain", "skeleton", "init", "seed", "optimizer", "error", "objective", "violation", "seconds", "approximation_seconds",
                 "inference_seconds", "evaluations", "iterations"};
  // domain -> optimizer -> per-init values
  std::map<std::string, std::map<std::string, std::vector<double>>> err, sec, approx, infer;
  for (const auto& d : domains) {
    const bench::BenchmarkData data = bench::load_benchmarks(cfg.domains / d.name);
    const std::vector<std::string>& actions = data.optimizers_skeleton;
    const std::string skel = bench::join_actions(actions);
    std::mt19937_64 rng(cfg.seed);
    for (int i = 0; i < cfg.inits; ++i) {
      const planner::Target target = bench::random_target(data.targets, d.geometry, rng, true);
      planner::SkeletonObjective objective(d.geometry, library, actions, d.geometry.initial, target);
      const std::uint64_t seed = cfg.seed * 1000003u + static_cast<std::uint64_t>(i);
      for (const auto& m : methods) {
        const planner::OptimizerResult r = opt.at(m)->optimize(objective, seed);
        const planner::Evaluation ev = objective.details(r.z);
        spdlog::info("{} init {} {}: error {:.4f}, {:.3f} s ({} evaluations)", d.name, i, m, ev.final_error, r.seconds, r.evaluations);
        raw.add_row({d.name, skel, std::to_string(i), std::to_string(seed), m, fixed(ev.final_error, 6), fixed(r.objective, 6),
                     fixed(ev.violation, 6), fixed(r.seconds, 6), fixed(m == "ttgo" ? r.approximation_seconds : 0.0, 6),
                     fixed(m == "ttgo" ? r.inference_seconds : 0.0, 6), std::to_string(r.evaluations), std::to_string(r.iterations)});
        err[d.name][m].push_back(ev.final_error);
        sec[d.name][m].push_back(r.seconds);
        approx[d.name][m].push_back(r.approximation_seconds);
        infer[d.name][m].push_back(r.inference_seconds);
      }
    }
  }

  report::Table t;
  t.columns = {"domain", "optimizer", "error", "error (paper)", "time (s)", "time (s, paper)", "TTGO inference (s)", "TTGO inference (s, paper)"};
  for (const auto& d : domains)
    for (const auto& m : methods) {
      const OptimizerPaperRow& p = paper_optimizers().at(d.name).at(m);
      const bool tt = m == "ttgo";
      // For TTGO the paper's "time" column is its approximation stage (TT-cross of the objective).
      const MeanStd time = mean_std(tt ? approx[d.name][m] : sec[d.name][m]);
      t.add_row({d.name, tt ? "ttgo (time = approximation)" : m, fixed(mean_std(err[d.name][m]), 3), paper_cell(p.err, p.err_sd, 2),
                 fixed(time, 3), paper_cell(p.time, p.time_sd, 2), tt ? fixed(mean_std(infer[d.name][m]), 4) : "—",
                 tt ? paper_cell(p.infer, p.infer_sd, 3) : "—"});
    }
  std::cout << "\nTable II — subgoal optimisation, " << cfg.inits << " random initialisations per domain (mean ± std)\n\n";
  report::print_markdown(t, std::cout);
  if (!cfg.csv.empty()) report::write_csv(raw, cfg.csv);
  if (!cfg.svg.empty()) {
    report::BarChart e{"Table II: final error (L2, m and rad)", "error", {}, {}, true};
    report::BarChart s{"Table II: optimiser time (TTGO: approximation + inference)", "time (s)", {}, {}, true};
    for (const auto& d : domains) e.groups.push_back(d.name), s.groups.push_back(d.name);
    for (const auto& m : methods) {
      report::BarSeries se{m, {}, {}}, ss{m, {}, {}}, pe{m + " (paper)", {}, {}}, ps{m + " (paper)", {}, {}};
      for (const auto& d : domains) {
        const MeanStd me = mean_std(err[d.name][m]), ms = mean_std(sec[d.name][m]);
        const OptimizerPaperRow& p = paper_optimizers().at(d.name).at(m);
        se.values.push_back(me.mean), se.errors.push_back(me.std);
        ss.values.push_back(ms.mean), ss.errors.push_back(ms.std);
        pe.values.push_back(p.err), pe.errors.push_back(p.err_sd);
        ps.values.push_back(p.time + (std::isfinite(p.infer) ? p.infer : 0.0)), ps.errors.push_back(p.time_sd);
      }
      e.series.push_back(se), e.series.push_back(pe);
      s.series.push_back(ss), s.series.push_back(ps);
    }
    report::write_svg(std::vector<report::BarChart>{e, s}, cfg.svg);
  }
}

}  // namespace

void add_optimizers_bench(CLI::App& app) {
  auto cfg = std::make_shared<OptimizersConfig>();
  CLI::App* sub = app.add_subcommand(
      "optimizers",
      "Table II: TTGO, random shooting and CEM-MD on the subgoals of one skeleton per domain (npm push_wall-pivot-pull_center, "
      "ppm push_wall-pivot-pull_center-pick_center, pm pick_tool-place_toolmove-pull_tool-place_tool-pick_object), random "
      "initialisations (target and seed); error = L2 final-vs-target configuration (m and rad), time in s");
  sub->add_option("--store", cfg->store, "model store with the domains' skills (missing ones are trained with --train-profile) (default: models/store)");
  sub->add_option("--domains", cfg->domains, "directory of the domain folders (default: models/domains)");
  sub->add_option("--domain", cfg->domain_list, "domains to run (default: npm ppm pm)")->check(CLI::IsMember(bench::domain_names()));
  sub->add_option("--train-profile", cfg->train_profile, "TTPI profile for skills missing from the store: quick, paper, tiny (default: quick)")
      ->check(CLI::IsMember({"quick", "paper", "tiny"}));
  sub->add_option("--inits", cfg->inits, "random initialisations per domain, [1, 10000] (default: 10, as the paper)")->check(CLI::Range(1, 10000));
  sub->add_option("--options", cfg->options,
                  "optimiser overrides as JSON {\"cem-md\": {...}, \"shooting\": {...}, \"ttgo\": {...}} with the config fields of "
                  "planner/core/optimizer.hpp (default: {} = the paper's settings: CEM C=1000, p=0.3, H=300, tol 1e-3)");
  sub->add_option("--seed", cfg->seed, "seed of the targets and the optimisers (default: 1)");
  sub->add_option("--threads", cfg->threads, "OpenMP threads, [1, 1024] (default: 1; on a busy machine also set OMP_WAIT_POLICY=passive)")->check(CLI::Range(1, 1024));
  sub->add_option("--csv", cfg->csv,
                  "write the raw rows: domain, skeleton, init, seed, optimizer, error (L2, m/rad), objective, violation (m/rad), seconds, "
                  "approximation_seconds, inference_seconds (TTGO; 0 otherwise), evaluations, iterations");
  sub->add_option("--svg", cfg->svg, "write a bar chart of error and time per domain and optimiser, ours next to the paper's");
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::planner
