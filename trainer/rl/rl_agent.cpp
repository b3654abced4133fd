#include "trainer/rl/rl_agent.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>

#include "common/policy/rollout.hpp"
#include "trainer/rl/agent_impl.hpp"

namespace lsp::trainer {
namespace detail {

StateEncoder::StateEncoder(const tt::Grid& grid) : grid_(grid) {
  for (const tt::Axis& a : grid_.axes()) features_ += a.is_categorical() ? (a.size() > 1 ? a.size() : 0) : 1;
}

void StateEncoder::encode(const tt::PointBatch& x, float* out) const {
  const Eigen::Index n = x.rows();
  for (Eigen::Index p = 0; p < n; ++p) {
    float* row = out + p * features_;
    int f = 0;
    for (int k = 0; k < grid_.dims(); ++k) {
      const tt::Axis& a = grid_.axis(k);
      if (!a.is_categorical()) {
        row[f++] = static_cast<float>((2.0 * x(p, k) - a.lo() - a.hi()) / (a.hi() - a.lo()));
      } else if (a.size() > 1) {
        const int hot = a.nearest(x(p, k));
        for (int i = 0; i < a.size(); ++i) row[f + i] = (i == hot) ? 1.0f : 0.0f;
        f += a.size();
      }
    }
  }
}

torch::Tensor StateEncoder::encode(const tt::PointBatch& x) const {
  torch::Tensor t = torch::empty({static_cast<long>(x.rows()), features_}, torch::kFloat32);
  encode(x, t.data_ptr<float>());
  return t;
}

torch::nn::Sequential mlp(int in, int hidden, int out, bool tanh_activation) {
  torch::nn::Sequential net;
  auto act = [&]() -> torch::nn::AnyModule {
    if (tanh_activation) return torch::nn::AnyModule(torch::nn::Tanh());
    return torch::nn::AnyModule(torch::nn::ReLU());
  };
  net->push_back(torch::nn::Linear(in, hidden));
  net->push_back(act());
  net->push_back(torch::nn::Linear(hidden, hidden));
  net->push_back(act());
  net->push_back(torch::nn::Linear(hidden, out));
  return net;
}

void orthogonal_init(torch::nn::Sequential& net, double hidden_gain, double output_gain) {
  torch::NoGradGuard no_grad;
  std::vector<std::shared_ptr<torch::nn::LinearImpl>> layers;
  for (const auto& m : net->children())
    if (auto lin = std::dynamic_pointer_cast<torch::nn::LinearImpl>(m)) layers.push_back(lin);
  for (std::size_t i = 0; i < layers.size(); ++i) {
    torch::nn::init::orthogonal_(layers[i]->weight, i + 1 == layers.size() ? output_gain : hidden_gain);
    torch::nn::init::zeros_(layers[i]->bias);
  }
}

SacActorImpl::SacActorImpl(int features, int hidden, int actions) {
  trunk = register_module("trunk", torch::nn::Sequential(torch::nn::Linear(features, hidden), torch::nn::ReLU(),
                                                         torch::nn::Linear(hidden, hidden), torch::nn::ReLU()));
  mean = register_module("mean", torch::nn::Linear(hidden, actions));
  log_std = register_module("log_std", torch::nn::Linear(hidden, actions));
}

std::pair<torch::Tensor, torch::Tensor> SacActorImpl::sample(const torch::Tensor& s) {
  const torch::Tensor h = trunk->forward(s);
  const torch::Tensor mu = mean->forward(h);
  // Bounds of Haarnoja et al.'s reference implementation: keep sigma in [2e-9, 7.4].
  const torch::Tensor ls = torch::clamp(log_std->forward(h), -20.0, 2.0);
  const torch::Tensor eps = torch::randn_like(mu);
  const torch::Tensor z = mu + torch::exp(ls) * eps;
  const torch::Tensor a = torch::tanh(z);
  // log pi(a) = log N(z) - sum log(1 - tanh(z)^2); log(1 - tanh^2 z) = 2 (log 2 - z - softplus(-2 z))
  // is the overflow-free form of the change-of-variables correction.
  const torch::Tensor log_normal = (-0.5 * eps.pow(2) - ls - kLogSqrt2Pi).sum(1);
  const torch::Tensor log_jac = (2.0 * (std::log(2.0) - z - torch::nn::functional::softplus(-2.0 * z))).sum(1);
  return {a, log_normal - log_jac};
}

torch::Tensor SacActorImpl::mean_action(const torch::Tensor& s) { return torch::tanh(mean->forward(trunk->forward(s))); }

PpoActorImpl::PpoActorImpl(int features, int hidden, int actions, double initial_log_std) {
  mean = register_module("mean", mlp(features, hidden, actions, true));
  orthogonal_init(mean, std::sqrt(2.0), 0.01);
  log_std = register_parameter("log_std", torch::full({actions}, initial_log_std, torch::kFloat32));
}

torch::Tensor PpoActorImpl::log_prob(const torch::Tensor& mu, const torch::Tensor& a) const {
  return (-0.5 * ((a - mu) * torch::exp(-log_std)).pow(2) - log_std - kLogSqrt2Pi).sum(1);
}

void check_profile_skill(const std::string& what, const std::string& skill) {
  if (skill.empty()) return;
  std::string allowed;
  for (const auto& n : skills::skill_names()) {
    if (n == skill) return;
    allowed += (allowed.empty() ? "" : ", ") + n;
  }
  throw std::invalid_argument(what + ": unknown skill '" + skill + "'; allowed: " + allowed + " or empty (generic budget)");
}

torch::Tensor PpoActorImpl::entropy() const { return (log_std + 0.5 + kLogSqrt2Pi).sum(); }

}  // namespace detail

RlAgent::Impl::Impl(Kind k, const skills::Skill& skill, double scale)
    : kind(k), encoder(skill.state_grid()), actions(skill), reward_scale(scale) {
  action_mid = (0.5 * (actions.lo() + actions.hi())).transpose();
  action_half = (0.5 * (actions.hi() - actions.lo())).transpose();
}

void RlAgent::Impl::build_sac(int hidden) {
  const int nf = encoder.features(), na = actions.dims();
  sac_actor = detail::SacActor(nf, hidden, na);
  q1 = detail::mlp(nf + na, hidden, 1, false);
  q2 = detail::mlp(nf + na, hidden, 1, false);
}

void RlAgent::Impl::build_ppo(int hidden, double initial_log_std) {
  const int nf = encoder.features(), na = actions.dims();
  ppo_actor = detail::PpoActor(nf, hidden, na, initial_log_std);
  critic = detail::mlp(nf, hidden, 1, true);
  detail::orthogonal_init(critic, std::sqrt(2.0), 1.0);
}

torch::Tensor RlAgent::Impl::mean_action(const torch::Tensor& features) const {
  if (kind == Kind::sac) return sac_actor.ptr()->mean_action(features);
  return torch::clamp(ppo_actor.ptr()->forward(features), -1.0, 1.0);
}

torch::Tensor RlAgent::Impl::critic_value(const torch::Tensor& features) const {
  if (kind == Kind::ppo) return critic.ptr()->forward(features).squeeze(1);
  const torch::Tensor sa = torch::cat({features, mean_action(features)}, 1);
  return torch::min(q1.ptr()->forward(sa), q2.ptr()->forward(sa)).squeeze(1);
}

void RlAgent::Impl::to_skill_actions(const tt::PointBatch& x, const torch::Tensor& a, tt::PointBatch& cont, tt::PointBatch& full) const {
  const torch::Tensor ac = a.contiguous();
  const Eigen::Index n = x.rows(), d = actions.dims();
  const float* pa = ac.data_ptr<float>();
  if (cont.rows() != n || cont.cols() != d) cont.resize(n, d);
  for (Eigen::Index p = 0; p < n; ++p)
    for (Eigen::Index j = 0; j < d; ++j) {
      const double v = std::clamp(static_cast<double>(pa[p * d + j]), -1.0, 1.0);
      cont(p, j) = action_mid(j) + action_half(j) * v;
    }
  actions.expand(x, cont, full);
}

RlAgent::RlAgent() = default;
RlAgent::RlAgent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RlAgent::~RlAgent() = default;
RlAgent::RlAgent(RlAgent&&) noexcept = default;
RlAgent& RlAgent::operator=(RlAgent&&) noexcept = default;

const RlAgent::Impl& RlAgent::impl() const {
  if (!impl_) throw std::logic_error("RlAgent: used before training (default-constructed agent)");
  return *impl_;
}

RlAgent::Kind RlAgent::kind() const { return impl().kind; }
std::string RlAgent::name() const { return impl().kind == Kind::sac ? "sac" : "ppo"; }
const RlTrainStats& RlAgent::stats() const { return impl().stats; }

namespace {

void act_with(const RlAgent::Impl& m, const tt::PointBatch& x, tt::PointBatch& u) {
  torch::NoGradGuard no_grad;
  const torch::Tensor a = m.mean_action(m.encoder.encode(x));
  tt::PointBatch cont;
  m.to_skill_actions(x, a, cont, u);
}

}  // namespace

void RlAgent::act(const tt::PointBatch& x, tt::PointBatch& u) const { act_with(impl(), x, u); }

Eigen::VectorXd RlAgent::value(const tt::PointBatch& x) const {
  const Impl& m = impl();
  torch::NoGradGuard no_grad;
  const torch::Tensor v = m.critic_value(m.encoder.encode(x)).to(torch::kFloat64).contiguous();
  return Eigen::Map<const Eigen::VectorXd>(v.data_ptr<double>(), x.rows()) / m.reward_scale;
}

policy::PolicyFunction RlAgent::policy_function() const {
  // Captures the networks, not this handle, so the function survives a move of the agent.
  const Impl* m = &impl();
  return [m](const tt::PointBatch& x, tt::PointBatch& u) { act_with(*m, x, u); };
}

EvalResult evaluate_agent(const skills::Skill& skill, const RlAgent& agent, const EvalConfig& c) {
  // trainer::evaluate is the one protocol: every method sees the same starts and pairs.
  return evaluate(skill, agent.policy_function(), [&](const tt::PointBatch& x) { return agent.value(x); }, c);
}

void validate(const RlRunConfig& c) {
  auto bad = [](const std::string& f, const std::string& v, const std::string& range) {
    throw std::invalid_argument("RL config: " + f + " = " + v + " is out of range; allowed " + range);
  };
  if (c.env_steps < 1 || c.env_steps > 10000000000LL) bad("env_steps", std::to_string(c.env_steps), "[1, 1e10]");
  if (c.envs < 1 || c.envs > 65536) bad("envs", std::to_string(c.envs), "[1, 65536]");
  if (c.horizon < 1 || c.horizon > 100000000) bad("horizon", std::to_string(c.horizon), "[1, 1e8]");
  if (c.hidden < 1 || c.hidden > 4096) bad("hidden", std::to_string(c.hidden), "[1, 4096]");
  if (!(c.learning_rate > 0.0 && c.learning_rate <= 1.0)) bad("learning_rate", std::to_string(c.learning_rate), "(0, 1]");
  if (!(c.reward_scale > 0.0 && c.reward_scale <= 1e6)) bad("reward_scale", std::to_string(c.reward_scale), "(0, 1e6]");
  if (c.threads < 1 || c.threads > 256) bad("threads", std::to_string(c.threads), "[1, 256]");
  if (!(c.time_budget >= 0.0 && c.time_budget <= 1e8)) bad("time_budget", std::to_string(c.time_budget), "[0, 1e8] s");
  if (c.checkpoints < 0 || c.checkpoints > 100000) bad("checkpoints", std::to_string(c.checkpoints), "[0, 100000]");
  if (c.validation_starts < 0 || c.validation_starts > 1000000) bad("validation_starts", std::to_string(c.validation_starts), "[0, 1e6]");
  if (c.validation_horizon < 1 || c.validation_horizon > 10000000) bad("validation_horizon", std::to_string(c.validation_horizon), "[1, 1e7]");
}

}  // namespace lsp::trainer
