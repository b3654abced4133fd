// The SAC / PPO job of the Table I batch: the method's profile for the budget, stopped by the
// budget's transitions or time (the spec's time_budget), the best checkpoint by validation success
// kept and saved in the job folder, a curve point at every checkpoint, the evaluation every method gets.
#include <chrono>
#include <cmath>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "trainer/bench/batch/runner.hpp"
#include "trainer/bench/table1/job_common.hpp"
#include "trainer/rl/ppo.hpp"
#include "trainer/rl/sac.hpp"

namespace lsp::trainer::table1 {
namespace {

// The spec's budget and checkpoints on a method's profile.
void apply(RlRunConfig& c, const nlohmann::json& spec, const TrainingProfile& prof) {
  c.seed = spec.at("seed").get<std::uint64_t>();
  c.threads = spec.at("threads").get<int>();
  c.cpu_clock = spec.at("clock").get<std::string>() == "cpu";
  c.checkpoints = spec.at("checkpoints").get<int>();
  c.validation_starts = prof.ttpi.validation_starts;
  c.validation_horizon = prof.ttpi.validation_rollout.steps;
  if (spec.value("tiny", false)) c.env_steps = 2000, c.envs = 8, c.horizon = 50;
  const double t = spec.value("time_budget", 0.0);
  if (t > 0.0) {
    c.time_budget = t;
    c.env_steps = 10000000000LL;  // the time decides
  }
}

batch::Row run_rl(const nlohmann::json& spec, const std::filesystem::path& dir, const std::filesystem::path& results_dir) {
  use_threads(spec);
  const double wall0 = wall_seconds();
  const std::string name = spec.at("skill").get<std::string>(), method = spec.at("method").get<std::string>();
  const std::string profile = spec.at("rl_profile").get<std::string>();
  const TrainingProfile prof = ttpi_profile(spec);
  const auto skill = skills::make_skill(name, prof.skill_overrides);
  const EvalConfig curve_eval = curve_config(spec);
  std::vector<CurvePoint> curve;
  const RlCheckpointCallback on_checkpoint = [&](const RlCheckpoint& ck, const policy::PolicyFunction& pi, const ValueFunction& v) {
    const EvalResult e = evaluate(*skill, pi, v, curve_eval);
    curve.push_back({ck.clock_seconds, static_cast<double>(ck.env_steps), e.success_rate, e.value_prediction, ck.validation_success});
  };
  RlAgent agent;
  if (method == "sac") {
    SacConfig c = sac_profile(profile, name);
    apply(c, spec, prof);
    if (spec.value("tiny", false)) c.learning_starts = 200, c.batch_size = 64;
    agent = train_sac(*skill, c, on_checkpoint);
  } else {
    PpoConfig c = ppo_profile(profile, name);
    apply(c, spec, prof);
    if (spec.value("tiny", false)) c.rollout_steps = 50;
    agent = train_ppo(*skill, c, on_checkpoint);
  }
  write_curve(dir, curve);
  const std::filesystem::path model = dir / (method + ".pt");
  save_agent(agent, model);
  const EvalConfig eval = eval_config(spec);
  const EvalResult r = evaluate_agent(*skill, agent, eval);
  write_pair_values(dir, agent.value(evaluation_pairs(skill->state_grid(), eval)));
  const RlTrainStats& st = agent.stats();
  batch::Row row = base_row(spec, eval, r);
  row["profile"] = profile;
  row["source"] = "trained in the batch";
  row["budget_seconds"] = cell(spec.value("time_budget", 0.0) > 0.0 ? spec["time_budget"].get<double>() : std::nan(""));
  row["train_seconds"] = cell(st.clock_seconds);
  row["transitions"] = std::to_string(st.env_steps);
  row["gradient_steps"] = std::to_string(st.gradient_steps);
  row["checkpoints"] = std::to_string(st.checkpoints.size());
  row["best_checkpoint_seconds"] = cell(st.best_checkpoint >= 0 ? st.checkpoints[st.best_checkpoint].clock_seconds : st.clock_seconds);
  row["model"] = std::filesystem::relative(model, results_dir).string();
  row["wall_seconds"] = cell(wall_seconds() - wall0);
  spdlog::info("{} {} seed {}: {:.1f} s of training ({} clock), {} transitions, best checkpoint at {} s, success {}, value prediction {}", name,
               method, spec.at("seed").get<int>(), st.clock_seconds, spec.at("clock").get<std::string>(), st.env_steps,
               row["best_checkpoint_seconds"], row["success_rate"], row["value_prediction"]);
  return row;
}

}  // namespace

void register_rl_executor() { batch::register_executor("table1-rl", run_rl); }
bool rl_built() { return true; }

}  // namespace lsp::trainer::table1
