#include "trainer/bench/table1/batch_jobs.hpp"

#include "lsp_bench_build.hpp"  // generated: LSP_BENCH_BUILD

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/policy/skill_model.hpp"
#include "trainer/bench/table1/budgets.hpp"
#include "trainer/bench/table1/job_common.hpp"
#include "trainer/ttpi/skill_store.hpp"

namespace lsp::trainer::table1 {
namespace {

const std::vector<std::string> kMethods = {"ttpi", "sac", "ppo"};

bool is_rl(const std::string& method) { return method != "ttpi"; }

// The spec fields every job of the request has.
nlohmann::json common_spec(const BatchRequest& r, const Budget& b, const std::string& skill, const std::string& method, int seed) {
  return {{"skill", skill},
          {"method", method},
          {"budget", is_rl(method) ? b.name : b.ttpi_profile},
          {"seed", seed},
          {"ttpi_profile", b.ttpi_profile},
          {"rl_profile", b.rl_profile},
          {"tiny", b.tiny},
          {"starts", r.starts},
          {"pairs", r.pairs},
          {"eval_seed", r.eval_seed},
          {"curve_starts", r.curve_starts},
          {"curve_pairs", r.curve_pairs},
          {"checkpoints", r.checkpoints},
          {"threads", r.threads},
          {"clock", r.clock},
          {"store", r.store}};
}

// The stored TTPI model's wall-clock training time (for budgets when no TTPI job is in the batch).
double stored_train_seconds(const std::string& store, const std::string& skill) {
  if (store.empty()) return std::nan("");
  const auto file = store::model_path(store, skill);
  if (!std::filesystem::exists(file)) return std::nan("");
  return store::load_model(file).metadata.value("metrics", nlohmann::json::object()).value("train_seconds", std::nan(""));
}

// The earlier skill of the list with the same dynamics, rewards and grids, or "".
std::string twin_of(const std::vector<std::string>& skills, std::size_t i, const std::string& ttpi_profile) {
  const auto make = [&](const std::string& n) { return skills::make_skill(n, make_profile(ttpi_profile, n).skill_overrides); };
  const auto s = make(skills[i]);
  for (std::size_t j = 0; j < i; ++j)
    if (same_dynamics(*make(skills[j]), *s)) return skills[j];
  return "";
}

// Reference returns at the evaluation pairs: rollouts of the TTPI model of the first seed over the
// reference horizon (with gamma = 0.99 the tail after 1000 steps is below 5e-5 of the return range).
batch::Row run_reference(const nlohmann::json& spec, const std::filesystem::path& dir, const std::filesystem::path& results_dir) {
  use_threads(spec);
  const double wall0 = wall_seconds();
  const std::string name = spec.at("skill").get<std::string>();
  const std::string of = spec.at("policy_of").get<std::string>();
  const nlohmann::json prev = nlohmann::json::parse(std::ifstream(results_dir / "jobs" / of / "result.json"));
  std::filesystem::path model = prev.at("row").at("model").get<std::string>();
  if (model.is_relative()) model = results_dir / model;
  const policy::SkillModel m = policy::load_skill_model(model.parent_path(), name);
  const EvalConfig eval = eval_config(spec);
  policy::RolloutConfig rc = eval.rollout;
  rc.steps = spec.at("reference_horizon").get<int>();
  const tt::PointBatch pairs = evaluation_pairs(m.skill->state_grid(), eval);
  const policy::RolloutResult r = policy::rollout(*m.skill, m.policy_function(), pairs, rc);
  write_pair_values(dir, r.discounted_return);
  batch::Row row = {{"budget", spec.at("budget").get<std::string>()},
                    {"skill", name},
                    {"method", "reference"},
                    {"seed", std::to_string(spec.at("seed").get<int>())},
                    {"profile", spec.at("ttpi_profile").get<std::string>()},
                    {"source", "returns of " + of + " over " + std::to_string(rc.steps) + " steps"},
                    {"clock", spec.at("clock").get<std::string>()},
                    {"success_rate", cell(r.success_rate())},
                    {"pairs", std::to_string(eval.pairs)},
                    {"horizon", std::to_string(rc.steps)},
                    {"eval_seed", std::to_string(eval.seed)},
                    {"model", prev.at("row").at("model").get<std::string>()},
                    {"wall_seconds", cell(wall_seconds() - wall0)},
                    {"build", LSP_BENCH_BUILD}};
  return row;
}

// A skill with the same dynamics as an earlier one: its twin's row and files, relabelled.
batch::Row run_share(const nlohmann::json& spec, const std::filesystem::path& dir, const std::filesystem::path& results_dir) {
  const std::string twin = spec.at("twin").get<std::string>();
  const std::filesystem::path from = results_dir / "jobs" / twin;
  const nlohmann::json prev = nlohmann::json::parse(std::ifstream(from / "result.json"));
  batch::Row row = prev.at("row").get<batch::Row>();
  row["skill"] = spec.at("skill").get<std::string>();
  row["shared_from"] = twin;
  row["source"] = "same dynamics as " + spec.at("twin_skill").get<std::string>() + ": its job's results";
  for (const char* f : {"curve.csv", "pair_values.csv"})
    if (std::filesystem::exists(from / f)) std::filesystem::copy_file(from / f, dir / f, std::filesystem::copy_options::overwrite_existing);
  return row;
}

}  // namespace

std::vector<std::string> result_columns() {
  return {"id",          "budget",          "skill",      "method",       "seed",           "profile",     "source",
          "clock",       "budget_seconds",  "train_seconds", "wall_seconds", "transitions", "gradient_steps", "checkpoints",
          "best_checkpoint_seconds", "success_rate", "value_prediction", "mean_return", "starts", "pairs", "horizon",
          "eval_seed",   "eval_seconds",    "model",      "shared_from",  "build"};
}

std::string job_id(const std::string& budget_or_profile, const std::string& skill, const std::string& method, int seed) {
  return budget_or_profile + "-" + skill + "-" + method + "-s" + std::to_string(seed);
}

std::string reference_id(const std::string& ttpi_profile, const std::string& skill) { return "reference-" + ttpi_profile + "-" + skill; }

std::vector<batch::Job> make_jobs(const BatchRequest& r) {
  for (const auto& m : r.methods)
    if (std::find(kMethods.begin(), kMethods.end(), m) == kMethods.end())
      throw std::invalid_argument("--methods: unknown method '" + m + "'; allowed: ttpi, sac, ppo");
  const auto known = skills::skill_names();
  for (const auto& s : r.skills)
    if (std::find(known.begin(), known.end(), s) == known.end()) skills::make_skill(s);  // throws, naming the allowed skills
  if (r.seeds < 1 || r.seeds > 1000) throw std::invalid_argument("--seeds = " + std::to_string(r.seeds) + " is outside [1, 1000]");
  if (r.clock != "wall" && r.clock != "cpu") throw std::invalid_argument("--clock '" + r.clock + "'; allowed: wall, cpu");
  const bool want_rl = std::any_of(r.methods.begin(), r.methods.end(), is_rl);
  if (want_rl && !rl_built()) spdlog::warn("SAC and PPO are not built (libtorch not found or LSP_WITH_TORCH=OFF): TTPI jobs only");
  const bool want_ttpi = std::find(r.methods.begin(), r.methods.end(), "ttpi") != r.methods.end();

  std::vector<batch::Job> jobs;
  std::map<std::string, bool> have;
  auto add = [&](batch::Job j) {
    if (have[j.id]) return;
    have[j.id] = true;
    jobs.push_back(std::move(j));
  };
  for (const std::string& bn : r.budgets) {
    const Budget& b = budget(bn);
    std::vector<std::string> twins;
    for (std::size_t i = 0; i < r.skills.size(); ++i) twins.push_back(twin_of(r.skills, i, b.ttpi_profile));
    auto label = [&](const std::string& skill, const std::string& m, int seed) { return bn + " " + skill + " " + m + " seed " + std::to_string(seed); };
    // A twin's jobs are copies of the earlier skill's.
    auto shared = [&](std::size_t i, const std::string& own_id, const std::string& twin_id, const std::string& m, int seed) {
      batch::Job j{own_id, "table1-share", common_spec(r, b, r.skills[i], m, seed), {twin_id}, 0.0,
                   label(r.skills[i], m, seed) + " (same as " + twins[i] + ")"};
      j.spec["twin"] = twin_id;
      j.spec["twin_skill"] = twins[i];
      return j;
    };
    // Seed by seed, so that an interrupted batch has whole seeds of every skill and method; within a
    // seed TTPI and the references first (the SAC / PPO time budgets are TTPI's measured times).
    for (int seed = 1; seed <= r.seeds; ++seed) {
      for (std::size_t i = 0; i < r.skills.size() && want_ttpi; ++i) {
        const std::string& skill = r.skills[i];
        const std::string& twin = twins[i];
        const std::string id = job_id("ttpi-" + b.ttpi_profile, skill, "ttpi", seed);
        if (!twin.empty())
          add(shared(i, id, job_id("ttpi-" + b.ttpi_profile, twin, "ttpi", seed), "ttpi", seed));
        else
          add({id, "table1-ttpi", common_spec(r, b, skill, "ttpi", seed), {}, stored_train_seconds(r.store, skill), label(skill, "ttpi", seed)});
        if (seed > 1) continue;
        // Ground truth for every method's V at the evaluation pairs.
        const std::string ref = reference_id(b.ttpi_profile, skill);
        if (!twin.empty()) {
          add(shared(i, ref, reference_id(b.ttpi_profile, twin), "reference", 1));
          continue;
        }
        batch::Job j{ref, "table1-reference", common_spec(r, b, skill, "reference", 1), {id}, 0.0, bn + " " + skill + " reference returns"};
        j.spec["budget"] = b.ttpi_profile;
        j.spec["policy_of"] = id;
        j.spec["reference_horizon"] = r.reference_horizon;
        add(std::move(j));
      }
      if (!rl_built()) continue;
      for (std::size_t i = 0; i < r.skills.size(); ++i)
        for (const std::string& m : r.methods) {
          if (!is_rl(m)) continue;
          const std::string& skill = r.skills[i];
          const std::string id = job_id(bn, skill, m, seed);
          if (!twins[i].empty()) {
            add(shared(i, id, job_id(bn, twins[i], m, seed), m, seed));
            continue;
          }
          batch::Job j{id, "table1-rl", common_spec(r, b, skill, m, seed), {}, 0.0, label(skill, m, seed)};
          if (b.ttpi_time_factor > 0.0) {
            j.spec["ttpi_time_factor"] = b.ttpi_time_factor;
            if (want_ttpi) {
              j.after.push_back(job_id("ttpi-" + b.ttpi_profile, skill, "ttpi", seed));
            } else {
              const double t = stored_train_seconds(r.store, skill);
              if (!std::isfinite(t))
                throw std::invalid_argument("--budget " + bn + " needs TTPI's training time on " + skill +
                                            ": add ttpi to --methods or give a --store with a trained " + skill + " model");
              j.spec["time_budget"] = b.ttpi_time_factor * t;
              j.expected_seconds = j.spec["time_budget"].get<double>();
            }
          } else if (b.paper_minutes) {
            const auto cellp = paper_cell(skill, m);
            if (!cellp) throw std::invalid_argument("--budget paper: the paper has no training time for " + skill + " / " + m);
            j.spec["time_budget"] = 60.0 * cellp->minutes;
            j.expected_seconds = j.spec["time_budget"].get<double>();
          }
          add(std::move(j));
        }
    }
  }
  return jobs;
}

void prepare_job(batch::Job& job, const std::vector<const batch::Row*>& deps) {
  if (!job.spec.contains("ttpi_time_factor") || job.spec.contains("time_budget")) return;
  for (const batch::Row* d : deps) {
    if (d == nullptr || d->at("method") != "ttpi") continue;
    const double t = number(d->at("train_seconds"));
    if (!(t > 0.0)) throw std::runtime_error("job " + job.id + ": the TTPI job " + d->at("id") + " recorded no training time");
    job.spec["time_budget"] = job.spec["ttpi_time_factor"].get<double>() * t;
    job.expected_seconds = job.spec["time_budget"].get<double>();
    return;
  }
}

void register_executors() {
  register_ttpi_executor();
  register_rl_executor();
  batch::register_executor("table1-reference", run_reference);
  batch::register_executor("table1-share", run_share);
}

}  // namespace lsp::trainer::table1
