// lsp-rl: trains the SAC or PPO baseline on one skill and evaluates it exactly as lsp-train evaluates
// TTPI (same starts, pairs and horizon as the TTPI profile of the same name). Prints one JSON object.
// Exit codes: 0 success, 2 bad input (one line naming the flag, the value and the allowed range), 1 other.

#include <cstdint>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "common/skills/skill.hpp"
#include "trainer/rl/ppo.hpp"
#include "trainer/rl/sac.hpp"
#include "trainer/ttpi/profiles.hpp"

using namespace lsp;

int main(int argc, char** argv) {
  CLI::App app{"lsp-rl: train and evaluate the SAC / PPO baseline of one skill (paper Table I)"};
  std::string skill_name, method = "sac", profile = "quick";
  std::int64_t env_steps = 0;
  int envs = 0, horizon = 0, threads = 1, starts = -1, pairs = -1;
  std::uint64_t seed = 1;
  bool verbose = false;
  app.add_option("--skill", skill_name, "Skill to train: push, pivot, pull, pick, place")->required();
  app.add_option("--method", method, "sac or ppo (default sac)");
  app.add_option("--profile", profile,
                 "quick or paper: the RL budget (sac_profile / ppo_profile) and the TTPI evaluation settings of that "
                 "name (default quick)");
  app.add_option("--env-steps", env_steps, "Training budget, environment transitions (default: the profile's)");
  app.add_option("--envs", envs, "Episodes simulated in parallel (default: the profile's)");
  app.add_option("--horizon", horizon,
                 "Training episode length, steps (default: the profile's: quick 200, paper 1e4)");
  app.add_option("--threads", threads, "libtorch intra-op threads, [1, 256] (default 1)");
  app.add_option("--seed", seed, "Seed of the training run (default 1); evaluation uses the profile's seed");
  app.add_option("--starts", starts, "Evaluation starts for the success rate (default: the profile's, 1000 for paper)");
  app.add_option("--pairs", pairs, "Evaluation state pairs for the value prediction (default: the profile's)");
  app.add_flag("-v,--verbose", verbose, "Log training progress (info level)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);

  try {
    if (method != "sac" && method != "ppo") throw std::invalid_argument("--method = '" + method + "'; allowed: sac, ppo");
    if (profile != "quick" && profile != "paper") throw std::invalid_argument("--profile = '" + profile + "'; allowed: quick, paper");
    const trainer::TrainingProfile ttpi = trainer::make_profile(profile, skill_name);
    const auto skill = skills::make_skill(skill_name);
    trainer::EvalConfig eval = ttpi.eval;
    if (starts >= 0) eval.starts = starts;
    if (pairs >= 0) eval.pairs = pairs;
    trainer::validate(eval);

    auto apply = [&](trainer::RlRunConfig& c) {
      if (env_steps > 0) c.env_steps = env_steps;
      if (envs > 0) c.envs = envs;
      if (horizon > 0) c.horizon = horizon;
      c.threads = threads;
      c.seed = seed;
    };
    trainer::RlAgent agent;
    nlohmann::json config;
    if (method == "sac") {
      trainer::SacConfig c = trainer::sac_profile(profile, skill_name);
      apply(c);
      config = {{"env_steps", c.env_steps}, {"envs", c.envs}, {"horizon", c.horizon}, {"replay_ratio", c.replay_ratio}};
      agent = trainer::train_sac(*skill, c);
    } else {
      trainer::PpoConfig c = trainer::ppo_profile(profile, skill_name);
      apply(c);
      config = {{"env_steps", c.env_steps}, {"envs", c.envs}, {"horizon", c.horizon}, {"rollout_steps", c.rollout_steps}};
      agent = trainer::train_ppo(*skill, c);
    }
    const trainer::EvalResult r = trainer::evaluate_agent(*skill, agent, eval);
    const trainer::RlTrainStats& st = agent.stats();
    nlohmann::json out = {{"skill", skill_name},
                          {"method", method},
                          {"profile", profile},
                          {"config", config},
                          {"train_seconds", st.train_seconds},
                          {"gradient_steps", st.gradient_steps},
                          {"final_exploration", st.final_exploration},
                          {"first_episode_return", st.episode_returns.empty() ? 0.0 : st.episode_returns.front()},
                          {"last_episode_return", st.episode_returns.empty() ? 0.0 : st.episode_returns.back()},
                          {"success_rate", r.success_rate},
                          {"value_prediction", r.value_prediction},
                          {"mean_return", r.mean_return},
                          {"starts", r.starts},
                          {"pairs", r.pairs},
                          {"eval_horizon", eval.rollout.steps},
                          {"eval_seconds", r.seconds}};
    if (r.starts > 0) trainer::write_final_errors(r, out);
    std::cout << out.dump() << "\n";
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "lsp-rl: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lsp-rl: " << e.what() << "\n";
    return 1;
  }
}
