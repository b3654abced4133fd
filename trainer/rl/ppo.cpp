#include "trainer/rl/ppo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "trainer/rl/agent_impl.hpp"

namespace lsp::trainer {

PpoConfig ppo_profile(const std::string& profile, const std::string& skill) {
  detail::check_profile_skill("ppo_profile", skill);
  PpoConfig c;
  if (profile == "quick") {
    // 16 parallel episodes of 200 steps, 2048 transitions per iteration. Measured on 2 shared cores:
    // 1e5 steps (~20-40 s) solve pivot, pull, pick and place; push is not solved at 2e5 or 4e5 either
    // (success <= 0.015 with a fixed face), so every skill gets the same budget. Episodes as long as
    // the evaluation rollouts (300 steps) made no difference on pull (same binary: return -20.1 vs -20.0).
    c.env_steps = 100000;
    c.envs = 16;
    c.horizon = 200;
    c.rollout_steps = 128;
    return c;
  }
  if (profile == "paper") {
    // Stable-Baselines3 PPO defaults (the paper's implementation): one environment, 2048 steps per
    // iteration, minibatch 64, 10 epochs, GAE 0.95, clip 0.2; horizon 1e4 (paper Sec. V-A). The paper
    // gives no step budget; 2e6 steps is what its reported 9-45 min buy at SB3's speed.
    c.env_steps = 2000000;
    c.envs = 1;
    c.horizon = 10000;
    c.rollout_steps = 2048;
    return c;
  }
  throw std::invalid_argument("ppo_profile: unknown profile '" + profile + "'; allowed: quick, paper");
}

void validate(const PpoConfig& c) {
  validate(static_cast<const RlRunConfig&>(c));
  auto bad = [](const std::string& f, const std::string& v, const std::string& range) {
    throw std::invalid_argument("PpoConfig." + f + " = " + v + " is out of range; allowed " + range);
  };
  if (c.rollout_steps < 1 || c.rollout_steps > 10000000) bad("rollout_steps", std::to_string(c.rollout_steps), "[1, 1e7]");
  if (c.epochs < 1 || c.epochs > 1000) bad("epochs", std::to_string(c.epochs), "[1, 1000]");
  if (c.minibatch < 1 || c.minibatch > 10000000) bad("minibatch", std::to_string(c.minibatch), "[1, 1e7]");
  if (!(c.gae_lambda >= 0.0 && c.gae_lambda <= 1.0)) bad("gae_lambda", std::to_string(c.gae_lambda), "[0, 1]");
  if (!(c.clip > 0.0 && c.clip <= 10.0)) bad("clip", std::to_string(c.clip), "(0, 10]");
  if (!(c.value_coef >= 0.0 && c.value_coef <= 1e6)) bad("value_coef", std::to_string(c.value_coef), "[0, 1e6]");
  if (!(c.entropy_coef >= 0.0 && c.entropy_coef <= 1e6)) bad("entropy_coef", std::to_string(c.entropy_coef), "[0, 1e6]");
  if (!(c.max_grad_norm > 0.0 && c.max_grad_norm <= 1e6)) bad("max_grad_norm", std::to_string(c.max_grad_norm), "(0, 1e6]");
  if (!(c.initial_log_std >= -20.0 && c.initial_log_std <= 2.0)) bad("initial_log_std", std::to_string(c.initial_log_std), "[-20, 2]");
}

RlAgent train_ppo(const skills::Skill& skill, const PpoConfig& c, const RlCheckpointCallback& callback) {
  validate(c);
  const auto t0 = std::chrono::steady_clock::now();
  torch::manual_seed(c.seed);
  const detail::TorchThreads threads(c.threads);
  std::mt19937_64 rng(c.seed);

  auto m = std::make_unique<RlAgent::Impl>(RlAgent::Kind::ppo, skill, c.reward_scale);
  const int nf = m->encoder.features(), na = m->actions.dims();
  m->build_ppo(c.hidden, c.initial_log_std);
  std::vector<torch::Tensor> params = m->ppo_actor->parameters();
  for (const auto& p : m->critic->parameters()) params.push_back(p);
  torch::optim::Adam opt(params, torch::optim::AdamOptions(c.learning_rate));
  const double gamma = skill.gamma(), lambda = c.gae_lambda;

  const int n = c.envs, T = c.rollout_steps;
  const long rows = static_cast<long>(T) * n;
  const tt::Grid& grid = skill.state_grid();
  // Rollout storage for one iteration, reused by every iteration.
  torch::Tensor obs = torch::empty({rows, nf}, torch::kFloat32), act = torch::empty({rows, na}, torch::kFloat32);
  std::vector<float> logp(rows), val(rows), rew(rows), adv(rows), ret(rows), cut_value(rows), last_v(n);
  std::vector<char> cut(T);
  std::vector<std::int64_t> order(rows);
  tt::PointBatch x = sample_states(grid, n, 1.0, rng), x_next(n, grid.dims()), cont, full;
  Eigen::VectorXd r(n), ep_return = Eigen::VectorXd::Zero(n);
  double discount = 1.0;
  int t_episode = 0;
  RlTrainStats& st = m->stats;
  const std::int64_t log_every = std::max<std::int64_t>(1, c.env_steps / 10);
  std::int64_t next_log = log_every;

  auto values_at = [&](const tt::PointBatch& states, float* out) {
    torch::NoGradGuard no_grad;
    const torch::Tensor v = m->critic->forward(m->encoder.encode(states)).contiguous();
    std::memcpy(out, v.data_ptr<float>(), sizeof(float) * states.rows());
  };

  detail::Checkpointer budget(c, skill, *m, callback);
  while (!budget.spent()) {
    // Collect up to T steps of every episode (fewer when the step budget runs out; when the time
    // budget runs out the partial batch is dropped: its update would overrun the budget).
    int steps = 0;
    for (int t = 0; t < T && st.env_steps < c.env_steps; ++t, ++steps) {
      if (c.time_budget > 0.0 && budget.spent()) break;
      const long first = static_cast<long>(t) * n;
      float* fo = obs.data_ptr<float>() + first * nf;
      m->encoder.encode(x, fo);
      {
        torch::NoGradGuard no_grad;
        const torch::Tensor f = torch::from_blob(fo, {n, nf});
        const torch::Tensor mu = m->ppo_actor->forward(f);
        const torch::Tensor a = mu + torch::exp(m->ppo_actor->log_std) * torch::randn_like(mu);
        act.narrow(0, first, n).copy_(a);
        const torch::Tensor lp = m->ppo_actor->log_prob(mu, a).contiguous();
        const torch::Tensor v = m->critic->forward(f).contiguous();
        std::memcpy(&logp[first], lp.data_ptr<float>(), sizeof(float) * n);
        std::memcpy(&val[first], v.data_ptr<float>(), sizeof(float) * n);
        // The simulator gets the sample clipped into the box; the log-probability stays that of the
        // unclipped sample (Stable-Baselines3's convention for Box actions).
        m->to_skill_actions(x, a, cont, full);
      }
      skill.reward(x, full, r);
      skill.step(x, full, x_next);
      for (int p = 0; p < n; ++p) rew[first + p] = static_cast<float>(c.reward_scale * r(p));
      ep_return += discount * r;
      discount *= gamma;
      x.swap(x_next);
      st.env_steps += n;
      cut[t] = ++t_episode == c.horizon;
      if (cut[t]) {
        // Truncation, not termination: the advantage bootstraps from V of the state the episode was cut at.
        values_at(x, &cut_value[first]);
        st.episode_returns.push_back(ep_return.mean());
        x = sample_states(grid, n, 1.0, rng);
        ep_return.setZero();
        discount = 1.0;
        t_episode = 0;
      }
    }
    if (st.time_limited) break;
    // GAE(lambda) backwards in time: delta_t = r_t + gamma V(s_{t+1}) - V(s_t),
    // A_t = delta_t + gamma lambda A_{t+1}, the recursion cut where an episode was truncated.
    if (!cut[steps - 1]) values_at(x, last_v.data());
    for (int p = 0; p < n; ++p) {
      double gae = 0.0;
      for (int t = steps - 1; t >= 0; --t) {
        const long i = static_cast<long>(t) * n + p;
        double next_v;
        if (cut[t]) {
          next_v = cut_value[i];
          gae = 0.0;
        } else {
          next_v = (t == steps - 1) ? last_v[p] : val[i + n];
        }
        const double delta = rew[i] + gamma * next_v - val[i];
        gae = delta + gamma * lambda * gae;
        adv[i] = static_cast<float>(gae);
        ret[i] = static_cast<float>(gae + val[i]);
      }
    }

    // Minibatch epochs of the clipped surrogate + value loss - entropy bonus.
    const long used = static_cast<long>(steps) * n;
    const torch::Tensor t_logp = torch::from_blob(logp.data(), {used}), t_adv = torch::from_blob(adv.data(), {used});
    const torch::Tensor t_ret = torch::from_blob(ret.data(), {used});
    order.resize(used);
    const long mb = std::min<long>(c.minibatch, used);
    for (int epoch = 0; epoch < c.epochs; ++epoch) {
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), rng);
      for (long start = 0; start + mb <= used; start += mb) {
        const torch::Tensor idx = torch::from_blob(order.data() + start, {mb}, torch::kInt64);
        const torch::Tensor o = obs.index_select(0, idx), a = act.index_select(0, idx);
        const torch::Tensor lp_old = t_logp.index_select(0, idx), rt = t_ret.index_select(0, idx);
        torch::Tensor ad = t_adv.index_select(0, idx);
        if (mb > 1) ad = (ad - ad.mean()) / (ad.std() + 1e-8);
        const torch::Tensor mu = m->ppo_actor->forward(o);
        const torch::Tensor ratio = torch::exp(m->ppo_actor->log_prob(mu, a) - lp_old);
        const torch::Tensor surrogate = torch::min(ratio * ad, torch::clamp(ratio, 1.0 - c.clip, 1.0 + c.clip) * ad);
        const torch::Tensor value_loss = torch::mse_loss(m->critic->forward(o).squeeze(1), rt);
        const torch::Tensor loss = -surrogate.mean() + c.value_coef * value_loss - c.entropy_coef * m->ppo_actor->entropy();
        opt.zero_grad();
        loss.backward();
        torch::nn::utils::clip_grad_norm_(params, c.max_grad_norm);
        opt.step();
        ++st.gradient_steps;
      }
    }
    if (st.env_steps >= next_log) {
      next_log += log_every;
      spdlog::info("ppo {}: {} / {} steps, {} updates, policy std {:.4g}, last episode return {:.4g}", skill.name(), st.env_steps,
                   c.env_steps, st.gradient_steps, torch::exp(m->ppo_actor->log_std).mean().item<double>(),
                   st.episode_returns.empty() ? std::nan("") : st.episode_returns.back());
    }
    if (budget.due()) budget.checkpoint();
  }
  budget.finish();
  st.final_exploration = torch::exp(m->ppo_actor->log_std).mean().item<double>();
  st.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return RlAgent(std::move(m));
}

}  // namespace lsp::trainer
