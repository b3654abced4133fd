// `lsp-bench skills` (paper Table I): per skill (push, pivot, pull, pick/place) and method (TTPI, SAC,
// PPO), the success rate over random starts, the value prediction over random state pairs and the
// training time. Every method is evaluated by trainer::evaluate / evaluate_agent with one EvalConfig:
// the same seed, hence the same starts and pairs, the same horizon and the same skill object.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/policy/skill_model.hpp"
#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "trainer/bench/bench_report.hpp"
#include "trainer/bench/commands.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/profiles.hpp"
#include "trainer/ttpi/skill_store.hpp"
#include "trainer/ttpi/ttpi.hpp"
#if LSP_BENCH_HAS_RL
#include "trainer/rl/ppo.hpp"
#include "trainer/rl/sac.hpp"
#endif

namespace lsp::trainer {
namespace {

using bench::fixed;

struct SkillsConfig {
  std::string profile = "quick";
  std::string store;
  std::vector<std::string> skills = {"push", "pivot", "pull", "pick"};
  std::vector<std::string> methods = {"ttpi", "sac", "ppo"};
  int starts = 1000;
  int pairs = 1000;
  std::int64_t rl_steps = 0;
  std::uint64_t seed = 1;
  int threads = 2;
  std::string csv, svg;
};

// Paper Table I: success rate, value prediction, training minutes.
struct PaperCell {
  double success, prediction, minutes;
};
const std::map<std::string, std::map<std::string, PaperCell>>& paper() {
  static const std::map<std::string, std::map<std::string, PaperCell>> p = {
      {"push", {{"ttpi", {1.0, 0.85, 5.6}}, {"sac", {0.83, 0.63, 36.3}}, {"ppo", {0.95, 0.61, 44.8}}}},
      {"pivot", {{"ttpi", {1.0, 0.94, 0.9}}, {"sac", {1.0, 0.51, 16.0}}, {"ppo", {1.0, 0.68, 8.7}}}},
      {"pull", {{"ttpi", {1.0, 0.97, 1.1}}, {"sac", {1.0, 0.84, 16.5}}, {"ppo", {1.0, 0.72, 10.7}}}},
      {"pick", {{"ttpi", {1.0, 0.93, 1.67}}, {"sac", {0.98, 0.64, 33.6}}, {"ppo", {1.0, 0.66, 24.6}}}}};
  return p;
}
// pick and place share their dynamics (one trained model, as in the paper's "pick/place" row).
std::string row_name(const std::string& skill) { return skill == "pick" || skill == "place" ? "pick/place" : skill; }
std::string paper_key(const std::string& skill) { return skill == "place" ? "pick" : skill; }

struct Row {
  std::string skill, method, source;
  EvalResult eval;
  double train_minutes = NAN;
};

// TTPI: the stored model (trained with the profile into the store first when missing) or, without a
// store, a model trained here and not saved. The skill returned is the one every method then uses.
Row ttpi_row(const std::string& name, const SkillsConfig& cfg, const EvalConfig& eval, std::unique_ptr<skills::Skill>& skill) {
  Row row{name, "ttpi", "", {}, NAN};
  if (!cfg.store.empty()) {
    const std::filesystem::path dir = cfg.store;
    if (!std::filesystem::exists(store::model_path(dir, name))) {
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) throw std::runtime_error("--store '" + dir.string() + "': cannot create the directory: " + ec.message());
      spdlog::info("{}: no model in '{}', training it with the TTPI profile '{}'", name, dir.string(), cfg.profile);
      TrainRequest req;
      req.profile = cfg.profile;
      req.seed = cfg.seed;
      const auto out = train_skills({name}, dir, req);
      if (out.empty() || !out.front().saved) throw std::runtime_error("--store '" + dir.string() + "': training " + name + " saved no model");
      row.source = "trained into store";
    } else {
      row.source = "store";
    }
    policy::SkillModel m = policy::load_skill_model(dir, name);
    row.train_minutes = m.metadata.value("metrics", nlohmann::json::object()).value("train_seconds", NAN) / 60.0;
    if (m.metadata.contains("profile")) row.source += " (" + m.metadata["profile"].get<std::string>() + ")";
    row.eval = evaluate(*m.skill, m.policy_function(), m.value, eval);
    skill = std::move(m.skill);
    return row;
  }
  const TrainingProfile p = make_profile(cfg.profile, name);
  skill = skills::make_skill(name, p.skill_overrides);
  TtpiConfig t = p.ttpi;
  t.seed = cfg.seed;
  const TtpiResult r = train_ttpi(*skill, t);
  row.source = "trained here (" + cfg.profile + ")";
  row.train_minutes = r.seconds / 60.0;
  row.eval = evaluate(*skill, r.policy_function(*skill), r.value, eval);
  return row;
}

#if LSP_BENCH_HAS_RL
template <class Config>
void apply_budget(Config& c, const SkillsConfig& cfg) {
  c.seed = cfg.seed;
  c.threads = cfg.threads;
  if (cfg.profile == "tiny") {
    // A smoke test: a few hundred transitions in short episodes, enough to exercise every code path.
    c.env_steps = 2000, c.envs = 8, c.horizon = 50;
  }
  if (cfg.rl_steps > 0) c.env_steps = cfg.rl_steps;
}

Row rl_row(const std::string& name, const std::string& method, const skills::Skill& skill, const SkillsConfig& cfg, const EvalConfig& eval) {
  // The RL budgets exist for quick and paper; tiny shrinks quick's.
  const std::string budget = cfg.profile == "paper" ? "paper" : "quick";
  RlAgent agent;
  if (method == "sac") {
    SacConfig c = sac_profile(budget, name);
    apply_budget(c, cfg);
    if (cfg.profile == "tiny") c.learning_starts = 200, c.batch_size = 64;
    spdlog::info("{}: training SAC ({} transitions, {} parallel episodes of {} steps)", name, c.env_steps, c.envs, c.horizon);
    agent = train_sac(skill, c);
  } else {
    PpoConfig c = ppo_profile(budget, name);
    apply_budget(c, cfg);
    if (cfg.profile == "tiny") c.rollout_steps = 50;
    spdlog::info("{}: training PPO ({} transitions, {} parallel episodes of {} steps)", name, c.env_steps, c.envs, c.horizon);
    agent = train_ppo(skill, c);
  }
  Row row{name, method, cfg.profile == "tiny" ? "trained here (tiny budget)" : "trained here (" + budget + " budget)", {}, NAN};
  row.train_minutes = agent.stats().train_seconds / 60.0;
  row.eval = evaluate_agent(skill, agent, eval);
  return row;
}
#endif

void run(const SkillsConfig& cfg) {
  omp_set_num_threads(cfg.threads);
  std::vector<Row> rows;
  bool rl_missing = false;
  for (const std::string& name : cfg.skills) {
    // One EvalConfig per skill, from its TTPI profile (horizon), with the bench's starts, pairs and seed.
    EvalConfig eval = make_profile(cfg.profile, name).eval;
    eval.starts = cfg.starts;
    eval.pairs = cfg.pairs;
    eval.seed = cfg.seed;
    validate(eval);
    std::unique_ptr<skills::Skill> skill;
    bool have_ttpi = false;
    for (const std::string& method : cfg.methods) {
      if (method != "ttpi") continue;
      rows.push_back(ttpi_row(name, cfg, eval, skill));
      have_ttpi = true;
    }
    if (!have_ttpi) skill = skills::make_skill(name, make_profile(cfg.profile, name).skill_overrides);
    const Row* last = have_ttpi ? &rows.back() : nullptr;
    if (last)
      spdlog::info("{} ttpi: success {:.3f}, value prediction {:.3f}, {:.2f} min", name, last->eval.success_rate, last->eval.value_prediction,
                   last->train_minutes);
    for (const std::string& method : cfg.methods) {
      if (method == "ttpi") continue;
#if LSP_BENCH_HAS_RL
      rows.push_back(rl_row(name, method, *skill, cfg, eval));
      spdlog::info("{} {}: success {:.3f}, value prediction {:.3f}, {:.2f} min", name, method, rows.back().eval.success_rate,
                   rows.back().eval.value_prediction, rows.back().train_minutes);
#else
      rl_missing = true;
#endif
    }
  }

  bench::Table raw;
  raw.columns = {"skill", "method", "profile", "source", "success_rate", "value_prediction", "train_minutes", "eval_seconds", "mean_return",
                 "starts", "pairs", "horizon_steps", "eval_seed"};
  bench::Table t;
  t.columns = {"skill", "method", "success rate", "success (paper)", "value prediction", "value pred. (paper)", "time (min)", "time (min, paper)"};
  for (const Row& r : rows) {
    const EvalConfig e = [&] {
      EvalConfig c = make_profile(cfg.profile, r.skill).eval;
      return c;
    }();
    raw.add_row({r.skill, r.method, cfg.profile, r.source, fixed(r.eval.success_rate, 4), fixed(r.eval.value_prediction, 4), fixed(r.train_minutes, 3),
                 fixed(r.eval.seconds, 2), fixed(r.eval.mean_return, 4), std::to_string(r.eval.starts), std::to_string(r.eval.pairs),
                 std::to_string(e.rollout.steps), std::to_string(cfg.seed)});
    const PaperCell& p = paper().at(paper_key(r.skill)).at(r.method);
    t.add_row({row_name(r.skill), r.method == "ttpi" ? "TTPI" : r.method == "sac" ? "SAC" : "PPO", fixed(r.eval.success_rate, 3), fixed(p.success, 2),
               fixed(r.eval.value_prediction, 3), fixed(p.prediction, 2), fixed(r.train_minutes, 2), fixed(p.minutes, 2)});
  }
  std::cout << "\nTable I — skills (profile " << cfg.profile << "; " << cfg.starts << " starts, " << cfg.pairs
            << " state pairs, the same for every method, seed " << cfg.seed << ")\n\n";
  bench::print_markdown(t, std::cout);
  if (rl_missing) std::cout << "\nThe SAC and PPO baselines are not built (libtorch not found or LSP_WITH_TORCH=OFF): TTPI rows only.\n";
  if (!cfg.csv.empty()) bench::write_csv(raw, cfg.csv);
  if (!cfg.svg.empty()) {
    std::vector<std::string> groups;
    for (const auto& s : cfg.skills) groups.push_back(row_name(s));
    bench::BarChart succ{"Table I: success rate", "success rate", groups, {}, false};
    bench::BarChart pred{"Table I: value prediction", "fraction of pairs ordered right", groups, {}, false};
    bench::BarChart mins{"Table I: training time", "minutes", groups, {}, true};
    std::vector<std::string> methods;
    for (const auto& m : cfg.methods)
      if (m == "ttpi" || !rl_missing) methods.push_back(m);
    for (const auto& m : methods) {
      const std::string label = m == "ttpi" ? "TTPI" : m == "sac" ? "SAC" : "PPO";
      bench::BarSeries s{label, {}, {}}, ps{label + " (paper)", {}, {}}, v{label, {}, {}}, pv{label + " (paper)", {}, {}}, n{label, {}, {}},
          pn{label + " (paper)", {}, {}};
      for (const auto& sk : cfg.skills) {
        const Row* r = nullptr;
        for (const Row& x : rows)
          if (x.skill == sk && x.method == m) r = &x;
        const PaperCell& p = paper().at(paper_key(sk)).at(m);
        s.values.push_back(r ? r->eval.success_rate : NAN), ps.values.push_back(p.success);
        v.values.push_back(r ? r->eval.value_prediction : NAN), pv.values.push_back(p.prediction);
        n.values.push_back(r ? r->train_minutes : NAN), pn.values.push_back(p.minutes);
      }
      succ.series.push_back(s), succ.series.push_back(ps);
      pred.series.push_back(v), pred.series.push_back(pv);
      mins.series.push_back(n), mins.series.push_back(pn);
    }
    bench::write_svg(std::vector<bench::BarChart>{succ, pred, mins}, cfg.svg);
  }
}

}  // namespace

void add_skills_bench(CLI::App& app) {
  auto cfg = std::make_shared<SkillsConfig>();
  CLI::App* sub = app.add_subcommand(
      "skills",
      "Table I: per skill and method (TTPI, SAC, PPO) the success rate over random starts, the value prediction over random state pairs "
      "(the same starts and pairs for every method, drawn once from --seed) and the training time (min)");
  sub->add_option("--profile", cfg->profile,
                  "budgets: quick (all of `skills` in < 15 min on 2 cores), paper (the paper's budgets: TTPI eps 1e-3, rmax 100; "
                  "SAC/PPO as Stable-Baselines3 with horizon 1e4), tiny (smoke test, seconds) (default: quick)")
      ->check(CLI::IsMember({"quick", "paper", "tiny"}));
  sub->add_option("--store", cfg->store,
                  "TTPI models from this store directory (a missing skill is trained with --profile and saved there); without it TTPI "
                  "trains here and saves nothing (default: none)");
  sub->add_option("--skills", cfg->skills, "skills to run; pick stands for the pick/place row (default: push pivot pull pick)")
      ->check(CLI::IsMember({"push", "pivot", "pull", "pick", "place"}));
  sub->add_option("--methods", cfg->methods, "methods to run: ttpi, sac, ppo (default: all three)")->check(CLI::IsMember({"ttpi", "sac", "ppo"}));
  sub->add_option("--starts", cfg->starts, "random starts for the success rate, [0, 1e7] (default: 1000, as the paper)")->check(CLI::Range(0, 10000000));
  sub->add_option("--pairs", cfg->pairs, "random state pairs for the value prediction, [0, 1e7] (default: 1000, as the paper)")
      ->check(CLI::Range(0, 10000000));
  sub->add_option("--rl-steps", cfg->rl_steps, "SAC/PPO training budget in environment transitions, overrides the profile's, [1, 1e10] (default: the profile's)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{10000000000}));
  sub->add_option("--seed", cfg->seed, "seed of the evaluation starts and pairs and of every training run (default: 1)");
  sub->add_option("--threads", cfg->threads, "OpenMP threads of the rollouts and TT-cross, libtorch threads of SAC/PPO, [1, 256] (default: 2; on a busy machine also set OMP_WAIT_POLICY=passive)")
      ->check(CLI::Range(1, 256));
  sub->add_option("--csv", cfg->csv,
                  "write the raw rows: skill, method, profile, source, success_rate, value_prediction (fractions), train_minutes, "
                  "eval_seconds, mean_return (discounted, reward units), starts, pairs, horizon_steps, eval_seed");
  sub->add_option("--svg", cfg->svg, "write bar charts of success rate, value prediction and training minutes, ours next to the paper's");
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::trainer
