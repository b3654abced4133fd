// `lsp-plan-bench planners` (paper Table III): LSP (MCTS + CEM-MD, with and without the symbolic goal) and
// the STAP-style baseline (breadth-first skeletons that reach the symbolic goal, first feasible one) on
// random targets per domain: time to the first solution, cumulative reward of the returned plan,
// sequence length; plus the skeleton families LSP finds and its final errors (the planner's targets).
//
// Cumulative reward: each step scores its skill's value at the step's skill state, normalised to [0, 1]
// by the value function's range, (V - V_min) / (V_max - V_min), so the best state of every skill scores
// 1 and a plan of K steps at most K (the paper's 3.0 for 3-step NPM plans). V_min and V_max are the
// extreme entries of the stored value TT over its grid, found by tt::estimate_range (beam search over
// the TT's entries, as TTGO does); interpolated values lie between grid entries, and a beam that
// misses the true extreme only makes the range smaller, so scores are clamped to [0, 1]. A step with
// two segments (a pick's approach and carry) scores the mean of its segments.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/tt/optimize.hpp"
#include "planner/core/planner.hpp"
#include "planner/core/verification.hpp"
#include "planner/bench/bench_planning.hpp"
#include "planner/bench/benchmark_data.hpp"
#include "common/report/bench_report.hpp"
#include "planner/bench/commands.hpp"

namespace lsp::planner {
namespace {

using report::fixed;
using report::kNaN;
using report::mean_std;
using report::MeanStd;

struct PlannersConfig {
  std::filesystem::path store = bench::default_store_dir();
  std::filesystem::path domains = bench::default_domains_dir();
  std::string train_profile = "quick";
  std::vector<std::string> domain_list = bench::domain_names();
  int targets = 10;
  int solutions = 5;
  int max_iterations = 100;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string csv, svg;
};

// Paper Table III: (mean, std) per domain.
struct PlannerPaperRow {
  double lsp_goal, lsp_goal_sd, stap_goal, stap_goal_sd, lsp_nogoal, lsp_nogoal_sd, lsp_reward, lsp_reward_sd, stap_reward, stap_reward_sd,
      length, length_sd;
};
const std::map<std::string, PlannerPaperRow>& paper_planners() {
  static const std::map<std::string, PlannerPaperRow> p = {{"npm", {0.14, 0.23, 0.06, 0.03, 0.27, 0.15, 3.0, 0.0, 2.4, 1.57, 3.0, 0.0}},
                                                    {"ppm", {0.17, 0.1, 0.08, 0.02, 0.22, 0.13, 2.9, 0.7, 1.88, 1.01, 2.9, 0.7}},
                                                    {"pm", {0.25, 0.15, 0.21, 0.02, 0.41, 0.02, 5.0, 0.0, 3.28, 0.62, 5.0, 0.0}}};
  return p;
}
// Paper Fig. 3: the skeleton families per domain.
const std::map<std::string, std::set<std::string>>& paper_families() {
  static const std::map<std::string, std::set<std::string>> f = {
      {"npm", {"push_wall-pivot-pull_center", "pull_wall-pivot-pull_center"}},
      {"ppm", {"push_edge-pick_edge", "pull_edge-pick_edge", "push_wall-pivot-pull_center-pick_center", "pull_wall-pivot-pull_center-pick_center"}},
      {"pm", {"pick_tool-place_toolmove-pull_tool-place_tool-pick_object"}}};
  return f;
}
// The planner's final-error targets (m and rad, L2) and first-solution median target (ms).
const std::map<std::string, double>& error_targets() {
  static const std::map<std::string, double> e = {{"npm", 0.02}, {"ppm", 0.05}, {"pm", 0.03}};
  return e;
}
constexpr double kFirstSolutionTargetMs = 30.0;

// Value range of each skill's value TT, for the normalised cumulative reward.
struct ValueRange {
  double lo = 0.0, hi = 1.0;
};

double cumulative_reward(const planner::Solution& s, const planner::SkillLibrary& lib, const std::map<std::string, ValueRange>& range) {
  const planner::Evaluation& ev = s.evaluation;
  double total = 0.0;
  for (size_t k = 0; k < ev.segment_states.size(); ++k) {
    const auto& segs = ev.segment_states[k];
    if (segs.empty()) continue;
    double step = 0.0;
    for (const Eigen::VectorXd& x : segs) {
      const std::string& skill = ev.skills[k];
      const store::NamedTT& v = lib.at(skill).tensor("value");
      tt::PointBatch p(1, x.size());
      p.row(0) = x.transpose();
      const ValueRange& r = range.at(skill);
      const double z = (v.tt.eval(v.grid, p)(0) - r.lo) / std::max(1e-300, r.hi - r.lo);
      step += std::clamp(z, 0.0, 1.0);
    }
    total += step / static_cast<double>(segs.size());
  }
  return total;
}

struct RunOutcome {
  bool solved = false;
  double first_s = kNaN, elapsed_s = 0.0, reward = kNaN, length = kNaN, error = kNaN;
  /// Eq. 8's value term of the best solution: the sum of its steps' values, in reward units.
  double value_term = kNaN;
  int solutions = 0;
  std::string best, families, status;
  std::vector<std::string> skeletons;
  /// Per skeleton family: solutions checked by policy rollouts and how many the rollouts confirmed.
  std::map<std::string, std::pair<int, int>> rollouts;
};

RunOutcome run_one(const planner::PlanningDomain& d, const planner::SkillLibrary& lib, const std::map<std::string, ValueRange>& range,
                   const planner::PlanQuery& q, const planner::ExecutorMap* verify_with) {
  const planner::PlanResult r = planner::plan(d, lib, q);
  RunOutcome o;
  o.status = r.stats.status;
  o.elapsed_s = r.stats.elapsed_ms / 1000.0;
  o.solutions = static_cast<int>(r.solutions.size());
  if (r.solutions.empty()) return o;
  o.solved = true;
  o.first_s = r.stats.first_solution_ms / 1000.0;
  const planner::Solution& best = r.solutions.front();
  o.best = bench::join_actions(best.actions);
  o.length = static_cast<double>(best.actions.size());
  o.error = best.evaluation.final_error;
  o.reward = cumulative_reward(best, lib, range);
  o.value_term = 0.0;
  for (double v : best.evaluation.values) o.value_term += v;
  std::set<std::string> fam;
  for (const auto& s : r.solutions) fam.insert(bench::join_actions(s.actions));
  for (const auto& f : fam) o.families += (o.families.empty() ? "" : ";") + f, o.skeletons.push_back(f);
  if (verify_with) {
    for (const auto& s : r.solutions) {
      auto& [checked, confirmed] = o.rollouts[bench::join_actions(s.actions)];
      ++checked;
      confirmed += planner::verify_solution(d.geometry, s, *verify_with).verified;
    }
  }
  return o;
}

void run(const PlannersConfig& cfg) {
  omp_set_num_threads(cfg.threads);
  std::vector<planner::PlanningDomain> domains;
  for (const auto& name : cfg.domain_list) domains.push_back(planner::load_planning_domain(cfg.domains / name));
  const std::vector<std::string> skills = bench::skills_for(domains);
  bench::ensure_store(cfg.store, skills, cfg.train_profile, cfg.seed);
  const planner::SkillLibrary library = planner::load_skill_library(cfg.store, skills);
  // The skill policies, to confirm LSP's plans by rollouts.
  std::map<std::string, policy::SkillModel> models;
  for (const auto& s : skills) models.emplace(s, policy::load_skill_model(cfg.store, s));
  const planner::ExecutorMap executors = planner::executors_from(models);
  std::map<std::string, ValueRange> range;
  for (const auto& s : skills) {
    const tt::EntryRange e = tt::estimate_range(library.at(s).tensor("value").tt);
    range[s] = {e.min, e.max};
    spdlog::debug("value range of {}: [{:.4g}, {:.4g}]", s, e.min, e.max);
  }

  report::Table raw;
  raw.columns = {"domain", "target", "method", "symbolic_goal", "solved", "first_solution_s", "elapsed_s", "solutions", "best_skeleton",
                 "sequence_length", "cumulative_reward", "value_term", "final_error", "status", "skeletons"};
  const std::vector<std::string> methods = {"lsp", "lsp_goal", "stap"};
  std::map<std::string, std::map<std::string, std::vector<RunOutcome>>> out;  // domain -> method -> per target
  for (const auto& d : domains) {
    if (!d.task.goal) throw std::runtime_error("domain '" + d.name + "': problem.pddl has no :goal (the STAP baseline needs one)");
    const bench::TargetRanges ranges = bench::load_benchmarks(cfg.domains / d.name).targets;
    std::mt19937_64 rng(cfg.seed);
    for (int i = 0; i < cfg.targets; ++i) {
      // A "variant" domain (PPM) alternates flat targets (edge family) and flipped ones (pivot family).
      const planner::Target target = bench::random_target(ranges, d.geometry, rng, i % 2 == 0);
      for (const auto& m : methods) {
        planner::PlanQuery q;
        q.initial = d.geometry.initial;
        q.target = target;
        q.symbolic_init = d.task.init;
        q.seed = cfg.seed * 1000003u + static_cast<std::uint64_t>(i);
        q.max_iterations = cfg.max_iterations;
        q.solutions = m == "stap" ? 1 : cfg.solutions;
        if (m != "lsp") q.symbolic_goal = d.task.goal;
        q.search = m == "stap" ? "stap" : "lsp";
        const RunOutcome o = run_one(d, library, range, q, m == "lsp" ? &executors : nullptr);
        spdlog::info("{} target {} {}: {} ({} solutions, first {:.3f} s, total {:.3f} s, error {:.4f}, reward {:.2f}) {}", d.name, i, m,
                     o.solved ? o.best : "no solution", o.solutions, o.first_s, o.elapsed_s, o.error, o.reward, o.status);
        raw.add_row({d.name, std::to_string(i), m, m == "lsp" ? "0" : "1", o.solved ? "1" : "0", fixed(o.first_s, 6), fixed(o.elapsed_s, 6),
                     std::to_string(o.solutions), o.best, fixed(o.length, 0), fixed(o.reward, 6), fixed(o.value_term, 6), fixed(o.error, 6), o.status, o.families});
        out[d.name][m].push_back(o);
      }
    }
  }

  auto collect = [&](const std::string& d, const std::string& m, double RunOutcome::*field) {
    std::vector<double> v;
    for (const auto& o : out[d][m]) v.push_back(o.*field);
    return v;
  };
  auto pc = [](double m, double sd, int dec) { return fixed(MeanStd{m, sd, 1}, dec); };
  report::Table t;
  t.columns = {"domain", "metric", "LSP", "LSP (paper)", "STAP", "STAP (paper)"};
  for (const auto& d : domains) {
    const PlannerPaperRow& p = paper_planners().at(d.name);
    t.add_row({d.name, "time to 1st solution, w/ sym. goal (s)", fixed(mean_std(collect(d.name, "lsp_goal", &RunOutcome::first_s)), 3),
               pc(p.lsp_goal, p.lsp_goal_sd, 2), fixed(mean_std(collect(d.name, "stap", &RunOutcome::first_s)), 3), pc(p.stap_goal, p.stap_goal_sd, 2)});
    t.add_row({d.name, "time to 1st solution, w/o sym. goal (s)", fixed(mean_std(collect(d.name, "lsp", &RunOutcome::first_s)), 3),
               pc(p.lsp_nogoal, p.lsp_nogoal_sd, 2), "NA", "NA"});
    t.add_row({d.name, "cumulative reward (normalised V, w/o goal for LSP)", fixed(mean_std(collect(d.name, "lsp", &RunOutcome::reward)), 2),
               pc(p.lsp_reward, p.lsp_reward_sd, 2), fixed(mean_std(collect(d.name, "stap", &RunOutcome::reward)), 2),
               pc(p.stap_reward, p.stap_reward_sd, 2)});
    t.add_row({d.name, "value term of Eq. 8 (sum of the steps' V, reward units)", fixed(mean_std(collect(d.name, "lsp", &RunOutcome::value_term)), 2),
               "NA", fixed(mean_std(collect(d.name, "stap", &RunOutcome::value_term)), 2), "NA"});
    t.add_row({d.name, "sequence length", fixed(mean_std(collect(d.name, "lsp", &RunOutcome::length)), 1), pc(p.length, p.length_sd, 1),
               fixed(mean_std(collect(d.name, "stap", &RunOutcome::length)), 1), "—"});
    int solved_lsp = 0, solved_stap = 0;
    for (const auto& o : out[d.name]["lsp"]) solved_lsp += o.solved;
    for (const auto& o : out[d.name]["stap"]) solved_stap += o.solved;
    t.add_row({d.name, "targets solved", std::to_string(solved_lsp) + "/" + std::to_string(cfg.targets), "10/10",
               std::to_string(solved_stap) + "/" + std::to_string(cfg.targets), "10/10"});
  }
  std::cout << "\nTable III — sequential skill planning, " << cfg.targets << " random targets per domain (mean ± std over solved targets)\n\n";
  report::print_markdown(t, std::cout);

  report::Table f;
  f.columns = {"domain", "skeleton families found by LSP (w/o goal)", "paper's families missing", "first solution median (ms)",
               "target (ms)", "final error mean / max", "target", "confirmed by rollouts, per family"};
  for (const auto& d : domains) {
    std::set<std::string> found;
    std::vector<double> first_ms, errors;
    std::map<std::string, std::pair<int, int>> rollouts;
    for (const auto& o : out[d.name]["lsp"]) {
      for (const auto& [fam, cc] : o.rollouts) rollouts[fam].first += cc.first, rollouts[fam].second += cc.second;
      found.insert(o.skeletons.begin(), o.skeletons.end());
      first_ms.push_back(o.first_s * 1000.0);
      errors.push_back(o.error);
    }
    std::string fam, missing;
    for (const auto& s : found) fam += (fam.empty() ? "" : ", ") + s;
    for (const auto& s : paper_families().at(d.name))
      if (!found.count(s)) missing += (missing.empty() ? "" : ", ") + s;
    double emax = kNaN;
    for (double e : errors)
      if (std::isfinite(e)) emax = std::isfinite(emax) ? std::max(emax, e) : e;
    std::string confirmed;
    for (const auto& [fam, cc] : rollouts)
      confirmed += (confirmed.empty() ? "" : ", ") + fam + " " + std::to_string(cc.second) + "/" + std::to_string(cc.first);
    f.add_row({d.name, fam.empty() ? "none" : fam, missing.empty() ? "none" : missing, fixed(report::median(first_ms), 1),
               "≤ " + fixed(kFirstSolutionTargetMs, 0), fixed(mean_std(errors).mean, 4) + " / " + fixed(emax, 4),
               "≤ " + fixed(error_targets().at(d.name), 2), confirmed.empty() ? "none" : confirmed});
  }
  std::cout << "\nLSP skeleton families, time to first solution and final error (targets)\n\n";
  report::print_markdown(f, std::cout);

  if (!cfg.csv.empty()) report::write_csv(raw, cfg.csv);
  if (!cfg.svg.empty()) {
    report::BarChart time{"Table III: time to first solution", "time (s)", {}, {}, true};
    report::BarChart reward{"Table III: cumulative reward (normalised value per step)", "cumulative reward", {}, {}, false};
    for (const auto& d : domains) time.groups.push_back(d.name), reward.groups.push_back(d.name);
    auto series = [&](const std::string& name, const std::string& m, double RunOutcome::*field) {
      report::BarSeries s{name, {}, {}};
      for (const auto& d : domains) {
        const MeanStd ms = mean_std(collect(d.name, m, field));
        s.values.push_back(ms.mean), s.errors.push_back(ms.std);
      }
      return s;
    };
    auto paper_series = [&](const std::string& name, double PlannerPaperRow::*m, double PlannerPaperRow::*sd) {
      report::BarSeries s{name, {}, {}};
      for (const auto& d : domains) s.values.push_back(paper_planners().at(d.name).*m), s.errors.push_back(paper_planners().at(d.name).*sd);
      return s;
    };
    time.series = {series("LSP w/ goal", "lsp_goal", &RunOutcome::first_s), paper_series("LSP w/ goal (paper)", &PlannerPaperRow::lsp_goal, &PlannerPaperRow::lsp_goal_sd),
                   series("STAP", "stap", &RunOutcome::first_s), paper_series("STAP (paper)", &PlannerPaperRow::stap_goal, &PlannerPaperRow::stap_goal_sd),
                   series("LSP w/o goal", "lsp", &RunOutcome::first_s),
                   paper_series("LSP w/o goal (paper)", &PlannerPaperRow::lsp_nogoal, &PlannerPaperRow::lsp_nogoal_sd)};
    reward.series = {series("LSP", "lsp", &RunOutcome::reward), paper_series("LSP (paper)", &PlannerPaperRow::lsp_reward, &PlannerPaperRow::lsp_reward_sd),
                     series("STAP", "stap", &RunOutcome::reward), paper_series("STAP (paper)", &PlannerPaperRow::stap_reward, &PlannerPaperRow::stap_reward_sd)};
    report::write_svg(std::vector<report::BarChart>{time, reward}, cfg.svg);
  }
}

}  // namespace

void add_planners_bench(CLI::App& app) {
  auto cfg = std::make_shared<PlannersConfig>();
  CLI::App* sub = app.add_subcommand(
      "planners",
      "Table III: LSP (with and without the symbolic goal) and the STAP-style baseline on random targets per domain: time to the first "
      "solution (s), cumulative reward (each step's value normalised to [0, 1] by its value TT's range) and Eq. 8's value term (the "
      "steps' values summed, reward units), sequence length; LSP's skeleton "
      "families, first-solution median and final errors");
  sub->add_option("--store", cfg->store, "model store with the domains' skills (missing ones are trained with --train-profile) (default: models/store)");
  sub->add_option("--domains", cfg->domains, "directory of the domain folders (default: models/domains)");
  sub->add_option("--domain", cfg->domain_list, "domains to run (default: npm ppm pm)")->check(CLI::IsMember(bench::domain_names()));
  sub->add_option("--train-profile", cfg->train_profile, "TTPI profile for skills missing from the store: quick, paper, tiny (default: quick)")
      ->check(CLI::IsMember({"quick", "paper", "tiny"}));
  sub->add_option("--targets", cfg->targets, "random targets per domain, [1, 10000] (default: 10, as the paper)")->check(CLI::Range(1, 10000));
  sub->add_option("--solutions", cfg->solutions, "LSP: stop after this many solutions N_s, [1, 100] (default: 5, as the paper); STAP stops at 1")
      ->check(CLI::Range(1, 100));
  sub->add_option("--max-iterations", cfg->max_iterations, "MCTS iterations (LSP) / skeletons tried (STAP), [1, 1e6] (default: 100, as the paper)")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--seed", cfg->seed, "seed of the targets and the searches (default: 1)");
  sub->add_option("--threads", cfg->threads, "OpenMP threads, [1, 1024] (default: 1; on a busy machine also set OMP_WAIT_POLICY=passive)")->check(CLI::Range(1, 1024));
  sub->add_option("--csv", cfg->csv,
                  "write the raw rows: domain, target, method (lsp = no symbolic goal, lsp_goal, stap), symbolic_goal (0/1), solved (0/1), "
                  "first_solution_s, elapsed_s, solutions, best_skeleton, sequence_length, cumulative_reward, value_term (Eq. 8's sum of the "
                  "steps' values, reward units), final_error (m/rad), status, "
                  "skeletons (distinct, ';'-separated); NA where there is no solution");
  sub->add_option("--svg", cfg->svg, "write bar charts of time and cumulative reward per domain, ours next to the paper's");
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::planner
