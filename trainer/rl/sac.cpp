#include "trainer/rl/sac.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "common/skills/registry.hpp"
#include "trainer/rl/agent_impl.hpp"

namespace lsp::trainer {
namespace {

/// Ring buffer of transitions (s, a, r, s') with s, s' already encoded as network features. There are
/// no terminal flags: skills never terminate, horizon cuts are truncations and bootstrap from s'.
class Replay {
 public:
  Replay(std::int64_t capacity, int features, int actions)
      : cap_(capacity), f_(features), a_(actions), s_(cap_ * f_), s2_(cap_ * f_), act_(cap_ * a_), r_(cap_) {}

  void add(const float* s, const float* a, const Eigen::VectorXd& r, double scale, const float* s2, Eigen::Index n) {
    for (Eigen::Index p = 0; p < n; ++p) {
      std::memcpy(&s_[next_ * f_], s + p * f_, sizeof(float) * f_);
      std::memcpy(&s2_[next_ * f_], s2 + p * f_, sizeof(float) * f_);
      std::memcpy(&act_[next_ * a_], a + p * a_, sizeof(float) * a_);
      r_[next_] = static_cast<float>(scale * r(p));
      next_ = (next_ + 1) % cap_;
      if (size_ < cap_) ++size_;
    }
  }

  /// Uniform sample with replacement into caller buffers of batch rows.
  void sample(int batch, std::mt19937_64& rng, float* s, float* a, float* r, float* s2) const {
    std::uniform_int_distribution<std::int64_t> pick(0, size_ - 1);
    for (int i = 0; i < batch; ++i) {
      const std::int64_t j = pick(rng);
      std::memcpy(s + i * f_, &s_[j * f_], sizeof(float) * f_);
      std::memcpy(s2 + i * f_, &s2_[j * f_], sizeof(float) * f_);
      std::memcpy(a + i * a_, &act_[j * a_], sizeof(float) * a_);
      r[i] = r_[j];
    }
  }

  std::int64_t size() const { return size_; }

 private:
  std::int64_t cap_;
  int f_, a_;
  std::vector<float> s_, s2_, act_, r_;
  std::int64_t next_ = 0, size_ = 0;
};

void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto src = from.parameters();
  auto dst = to.parameters();
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

void polyak(const torch::nn::Module& from, torch::nn::Module& to, double tau) {
  torch::NoGradGuard no_grad;
  const auto src = from.parameters();
  auto dst = to.parameters();
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].mul_(1.0 - tau).add_(src[i], tau);
}

std::vector<torch::Tensor> joined(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  std::vector<torch::Tensor> out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

}  // namespace

SacConfig sac_profile(const std::string& profile, const std::string& skill) {
  detail::check_profile_skill("sac_profile", skill);
  SacConfig c;
  if (profile == "quick") {
    // 16 parallel episodes of 200 steps, a gradient step every 4 transitions. Measured on 2 shared
    // cores (one seed): 20k steps (~35 s) solve pivot and pull; the 6-D pose skills (pick/place) need
    // 40k (~100 s; 20k: success 0). Push is not solved at 40k either (success 0 with a fixed face), so
    // it keeps the generic budget.
    c.env_steps = !skill.empty() && skills::skill_record(skill).world_dims == 6 ? 40000 : 20000;
    c.envs = 16;
    c.horizon = 200;
    c.replay_ratio = 0.25;
    return c;
  }
  if (profile == "paper") {
    // Stable-Baselines3 SAC defaults (the paper's implementation): one environment, one gradient step
    // per transition, 100 random steps, buffer 1e6, batch 256, tau 0.005; horizon 1e4 (paper Sec. V-A).
    // The paper gives no step budget; 3e5 steps is what its reported 16-36 min buy at SB3's speed.
    c.env_steps = 300000;
    c.envs = 1;
    c.horizon = 10000;
    c.replay_ratio = 1.0;
    c.learning_starts = 100;
    return c;
  }
  throw std::invalid_argument("sac_profile: unknown profile '" + profile + "'; allowed: quick, paper");
}

void validate(const SacConfig& c) {
  validate(static_cast<const RlRunConfig&>(c));
  auto bad = [](const std::string& f, const std::string& v, const std::string& range) {
    throw std::invalid_argument("SacConfig." + f + " = " + v + " is out of range; allowed " + range);
  };
  if (c.buffer_size < 1 || c.buffer_size > 100000000) bad("buffer_size", std::to_string(c.buffer_size), "[1, 1e8]");
  if (c.batch_size < 1 || c.batch_size > 1000000) bad("batch_size", std::to_string(c.batch_size), "[1, 1e6]");
  if (c.learning_starts < 0 || c.learning_starts > 10000000000LL) bad("learning_starts", std::to_string(c.learning_starts), "[0, 1e10]");
  if (!(c.replay_ratio > 0.0 && c.replay_ratio <= 1000.0)) bad("replay_ratio", std::to_string(c.replay_ratio), "(0, 1e3]");
  if (!(c.tau > 0.0 && c.tau <= 1.0)) bad("tau", std::to_string(c.tau), "(0, 1]");
  if (!(c.initial_alpha > 0.0 && c.initial_alpha <= 1e6)) bad("initial_alpha", std::to_string(c.initial_alpha), "(0, 1e6]");
  if (!(c.target_entropy_per_dim >= -1000.0 && c.target_entropy_per_dim <= 1000.0))
    bad("target_entropy_per_dim", std::to_string(c.target_entropy_per_dim), "[-1e3, 1e3]");
}

RlAgent train_sac(const skills::Skill& skill, const SacConfig& c, const RlCheckpointCallback& callback) {
  validate(c);
  const auto t0 = std::chrono::steady_clock::now();
  torch::manual_seed(c.seed);
  const detail::TorchThreads threads(c.threads);
  std::mt19937_64 rng(c.seed);

  auto m = std::make_unique<RlAgent::Impl>(RlAgent::Kind::sac, skill, c.reward_scale);
  const int nf = m->encoder.features(), na = m->actions.dims();
  m->build_sac(c.hidden);
  torch::nn::Sequential q1_target = detail::mlp(nf + na, c.hidden, 1, false);
  torch::nn::Sequential q2_target = detail::mlp(nf + na, c.hidden, 1, false);
  copy_parameters(*m->q1, *q1_target);
  copy_parameters(*m->q2, *q2_target);
  for (auto& p : joined(q1_target->parameters(), q2_target->parameters())) p.set_requires_grad(false);
  torch::Tensor log_alpha = torch::full({1}, std::log(c.initial_alpha), torch::TensorOptions().dtype(torch::kFloat32).requires_grad(true));
  torch::optim::Adam actor_opt(m->sac_actor->parameters(), torch::optim::AdamOptions(c.learning_rate));
  torch::optim::Adam critic_opt(joined(m->q1->parameters(), m->q2->parameters()), torch::optim::AdamOptions(c.learning_rate));
  torch::optim::Adam alpha_opt(std::vector<torch::Tensor>{log_alpha}, torch::optim::AdamOptions(c.learning_rate));
  const double target_entropy = c.target_entropy_per_dim * na;
  const double gamma = skill.gamma();

  const int n = c.envs, batch = c.batch_size;
  const tt::Grid& grid = skill.state_grid();
  Replay replay(std::min(c.buffer_size, c.env_steps), nf, na);
  detail::Checkpointer budget(c, skill, *m, callback);
  // Workspaces reused by every step and every update.
  std::vector<float> fx(static_cast<std::size_t>(n) * nf), fx2(fx.size()), a_net(static_cast<std::size_t>(n) * na);
  std::vector<float> bs(static_cast<std::size_t>(batch) * nf), bs2(bs.size()), ba(static_cast<std::size_t>(batch) * na), br(batch);
  tt::PointBatch x = sample_states(grid, n, 1.0, rng), x_next(n, grid.dims()), cont, full;
  Eigen::VectorXd r(n), ep_return = Eigen::VectorXd::Zero(n);
  double discount = 1.0, alpha = c.initial_alpha, credit = 0.0;
  int t_episode = 0;
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  RlTrainStats& st = m->stats;
  const std::int64_t log_every = std::max<std::int64_t>(1, c.env_steps / 10);
  std::int64_t next_log = log_every;

  auto update = [&]() {
    replay.sample(batch, rng, bs.data(), ba.data(), br.data(), bs2.data());
    const torch::Tensor s = torch::from_blob(bs.data(), {batch, nf});
    const torch::Tensor a = torch::from_blob(ba.data(), {batch, na});
    const torch::Tensor rew = torch::from_blob(br.data(), {batch});
    const torch::Tensor s2 = torch::from_blob(bs2.data(), {batch, nf});
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      auto [a2, logp2] = m->sac_actor->sample(s2);
      const torch::Tensor sa2 = torch::cat({s2, a2}, 1);
      const torch::Tensor q_next = torch::min(q1_target->forward(sa2), q2_target->forward(sa2)).squeeze(1);
      y = rew + gamma * (q_next - alpha * logp2);
    }
    // J_Q = E[1/2 (Q_i(s, a) - y)^2] for both critics against the same clipped double-Q target.
    const torch::Tensor sa = torch::cat({s, a}, 1);
    const torch::Tensor critic_loss =
        0.5 * (torch::mse_loss(m->q1->forward(sa).squeeze(1), y) + torch::mse_loss(m->q2->forward(sa).squeeze(1), y));
    critic_opt.zero_grad();
    critic_loss.backward();
    critic_opt.step();

    // J_pi = E[alpha log pi(a~|s) - min_i Q_i(s, a~)], a~ reparameterised; the critic gradients this
    // leaves behind are cleared by the next critic_opt.zero_grad().
    auto [a_new, logp] = m->sac_actor->sample(s);
    const torch::Tensor sa_new = torch::cat({s, a_new}, 1);
    const torch::Tensor q_new = torch::min(m->q1->forward(sa_new), m->q2->forward(sa_new)).squeeze(1);
    const torch::Tensor actor_loss = (alpha * logp - q_new).mean();
    actor_opt.zero_grad();
    actor_loss.backward();
    actor_opt.step();

    // J(alpha) = E[-alpha (log pi + target entropy)], optimised over log alpha (stays positive).
    const torch::Tensor alpha_loss = -(log_alpha * (logp.detach() + target_entropy)).mean();
    alpha_opt.zero_grad();
    alpha_loss.backward();
    alpha_opt.step();
    alpha = log_alpha.exp().item<double>();

    polyak(*m->q1, *q1_target, c.tau);
    polyak(*m->q2, *q2_target, c.tau);
    ++st.gradient_steps;
  };

  while (!budget.spent()) {
    m->encoder.encode(x, fx.data());
    if (st.env_steps < c.learning_starts) {
      for (float& v : a_net) v = uniform(rng);
    } else {
      torch::NoGradGuard no_grad;
      const torch::Tensor a = m->sac_actor->sample(torch::from_blob(fx.data(), {n, nf})).first.contiguous();
      std::memcpy(a_net.data(), a.data_ptr<float>(), sizeof(float) * a_net.size());
    }
    m->to_skill_actions(x, torch::from_blob(a_net.data(), {n, na}), cont, full);
    skill.reward(x, full, r);
    skill.step(x, full, x_next);
    ep_return += discount * r;
    discount *= gamma;
    m->encoder.encode(x_next, fx2.data());
    replay.add(fx.data(), a_net.data(), r, c.reward_scale, fx2.data(), n);
    x.swap(x_next);
    st.env_steps += n;
    if (++t_episode == c.horizon) {
      st.episode_returns.push_back(ep_return.mean());
      x = sample_states(grid, n, 1.0, rng);
      ep_return.setZero();
      discount = 1.0;
      t_episode = 0;
    }
    if (st.env_steps >= c.learning_starts && replay.size() >= batch) {
      credit += c.replay_ratio * n;
      for (; credit >= 1.0; credit -= 1.0) update();
    }
    if (st.env_steps >= next_log) {
      next_log += log_every;
      spdlog::info("sac {}: {} / {} steps, {} updates, alpha {:.4g}, last episode return {:.4g}", skill.name(), st.env_steps,
                   c.env_steps, st.gradient_steps, alpha,
                   st.episode_returns.empty() ? std::nan("") : st.episode_returns.back());
    }
    if (budget.due()) budget.checkpoint();
  }
  budget.finish();
  st.final_exploration = alpha;
  st.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return RlAgent(std::move(m));
}

}  // namespace lsp::trainer
