// The budget and checkpoints of an SAC / PPO run (detail::Checkpointer), and saving / loading the
// networks of an agent.
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/policy/rollout.hpp"
#include "trainer/rl/agent_impl.hpp"

namespace lsp::trainer {

std::vector<torch::Tensor> RlAgent::Impl::parameters() const {
  std::vector<torch::Tensor> out;
  auto add = [&](const std::vector<torch::Tensor>& ps) { out.insert(out.end(), ps.begin(), ps.end()); };
  if (kind == Kind::sac) {
    add(sac_actor->parameters());
    add(q1->parameters());
    add(q2->parameters());
  } else {
    add(ppo_actor->parameters());
    add(critic->parameters());
  }
  return out;
}

namespace detail {
namespace {

double wall_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::vector<torch::Tensor> copies(const std::vector<torch::Tensor>& ps) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> out;
  out.reserve(ps.size());
  for (const auto& p : ps) out.push_back(p.detach().clone());
  return out;
}

void assign(std::vector<torch::Tensor> to, const std::vector<torch::Tensor>& from) {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < to.size(); ++i) to[i].copy_(from[i]);
}

}  // namespace

Checkpointer::Checkpointer(const RlRunConfig& c, const skills::Skill& skill, RlAgent::Impl& m, const RlCheckpointCallback& callback)
    : c_(c), skill_(skill), m_(m), callback_(callback) {
  // Its own stream, so that validation leaves the training's random draws untouched.
  std::mt19937_64 rng(c.seed ^ 0x9e3779b97f4a7c15ULL);
  validation_ = sample_states(skill.state_grid(), c.checkpoints > 0 ? c.validation_starts : 0, 1.0, rng);
  start_ = now();
}

double Checkpointer::now() const { return c_.cpu_clock ? process_cpu_seconds() : wall_seconds(); }

double Checkpointer::clock() const { return now() - start_ - paused_; }

bool Checkpointer::spent() {
  if (m_.stats.env_steps >= c_.env_steps) return true;
  if (c_.time_budget > 0.0 && clock() >= c_.time_budget) {
    m_.stats.time_limited = true;
    return true;
  }
  return false;
}

bool Checkpointer::due() const {
  if (c_.checkpoints == 0) return false;
  // Checkpoint k (1-based) is due at fraction k / checkpoints of the budget that limits the run.
  const double next = static_cast<double>(taken_ + 1) / c_.checkpoints;
  const double steps = static_cast<double>(m_.stats.env_steps) / static_cast<double>(c_.env_steps);
  const double time = c_.time_budget > 0.0 ? clock() / c_.time_budget : 0.0;
  return std::max(steps, time) >= next;
}

void Checkpointer::checkpoint() {
  const double w0 = wall_seconds(), t0 = now();
  RlCheckpoint ck;
  ck.clock_seconds = clock();
  ck.env_steps = m_.stats.env_steps;
  ck.gradient_steps = m_.stats.gradient_steps;
  ck.validation_success = std::numeric_limits<double>::quiet_NaN();
  const RlAgent::Impl* m = &m_;
  const policy::PolicyFunction pi = [m](const tt::PointBatch& x, tt::PointBatch& u) {
    torch::NoGradGuard no_grad;
    tt::PointBatch cont;
    m->to_skill_actions(x, m->mean_action(m->encoder.encode(x)), cont, u);
  };
  if (validation_.rows() > 0) {
    policy::RolloutConfig rc;
    rc.steps = c_.validation_horizon;
    ck.validation_success = policy::rollout(skill_, pi, validation_, rc).success_rate();
    if (ck.validation_success >= best_success_) {
      best_success_ = ck.validation_success;
      best_ = copies(m_.parameters());
      m_.stats.best_checkpoint = static_cast<int>(m_.stats.checkpoints.size());
    }
  }
  m_.stats.checkpoints.push_back(ck);
  spdlog::info("{} {}: checkpoint {}/{} at {:.1f} s of budget clock, {} steps, {} updates, validation success {:.3f}",
               m_.kind == RlAgent::Kind::sac ? "sac" : "ppo", skill_.name(), taken_ + 1, c_.checkpoints, ck.clock_seconds, ck.env_steps,
               ck.gradient_steps, ck.validation_success);
  if (callback_) {
    const ValueFunction v = [m](const tt::PointBatch& x) {
      torch::NoGradGuard no_grad;
      const torch::Tensor t = m->critic_value(m->encoder.encode(x)).to(torch::kFloat64).contiguous();
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(t.data_ptr<double>(), x.rows()) / m->reward_scale);
    };
    callback_(ck, pi, v);
  }
  ++taken_;
  // Everything above is bookkeeping, not learning: the budget clock does not see it.
  paused_ += now() - t0;
  m_.stats.checkpoint_seconds += wall_seconds() - w0;
}

void Checkpointer::finish() {
  const auto& cks = m_.stats.checkpoints;
  const bool just_taken = !cks.empty() && cks.back().env_steps == m_.stats.env_steps && cks.back().gradient_steps == m_.stats.gradient_steps;
  if (c_.checkpoints > 0 && !just_taken) checkpoint();
  if (!best_.empty()) assign(m_.parameters(), best_);
  m_.stats.clock_seconds = clock();
}

}  // namespace detail

void save_agent(const RlAgent& agent, const std::filesystem::path& file) {
  const std::vector<torch::Tensor> ps = detail::copies(agent.impl().parameters());
  try {
    torch::save(ps, file.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error("save_agent '" + file.string() + "': " + e.what_without_backtrace());
  }
}

RlAgent load_agent(const skills::Skill& skill, RlAgent::Kind kind, int hidden, double reward_scale, const std::filesystem::path& file) {
  auto m = std::make_unique<RlAgent::Impl>(kind, skill, reward_scale);
  if (kind == RlAgent::Kind::sac)
    m->build_sac(hidden);
  else
    m->build_ppo(hidden, 0.0);
  std::vector<torch::Tensor> ps;
  try {
    torch::load(ps, file.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error("load_agent '" + file.string() + "': " + e.what_without_backtrace());
  }
  const std::vector<torch::Tensor> dst = m->parameters();
  bool match = ps.size() == dst.size();
  for (std::size_t i = 0; match && i < ps.size(); ++i) match = ps[i].sizes() == dst[i].sizes();
  if (!match)
    throw std::runtime_error("load_agent '" + file.string() + "': the networks there are not a " + (kind == RlAgent::Kind::sac ? "SAC" : "PPO") +
                             " agent with hidden width " + std::to_string(hidden) + " for skill " + skill.name());
  detail::assign(dst, ps);
  return RlAgent(std::move(m));
}

}  // namespace lsp::trainer
