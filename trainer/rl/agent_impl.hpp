#pragma once
// Internal to lsp_rl (includes libtorch): the networks of an RlAgent, the state encoding they read and
// the action scaling they write. Not installed, not included by any public header.

#include <cmath>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "trainer/rl/continuous_actions.hpp"
#include "trainer/rl/rl_agent.hpp"

namespace lsp::trainer::detail {

/// Network input of a state: continuous axes scaled to [-1, 1] over their box, categorical axes
/// one-hot (a face index is a label, not a magnitude). Wrapped angles stay linear too: (cos, sin)
/// features did not improve a quick-budget trial on pull and pick, and the Table I starts (centred
/// half of the box) never come near the +-pi seam.
class StateEncoder {
 public:
  StateEncoder() = default;
  explicit StateEncoder(const tt::Grid& grid);
  int features() const { return features_; }
  /// out: rows x features(), row-major floats (caller-owned).
  void encode(const tt::PointBatch& x, float* out) const;
  /// A new (N, features) float tensor.
  torch::Tensor encode(const tt::PointBatch& x) const;

 private:
  tt::Grid grid_;
  int features_ = 0;
};

/// Linear layers in -> hidden -> hidden -> out with tanh or ReLU between them.
torch::nn::Sequential mlp(int in, int hidden, int out, bool tanh_activation);

/// Orthogonal weights with the given gain, zero biases, for every Linear in the net (Stable-Baselines3's
/// PPO initialisation: sqrt(2) in hidden layers, 0.01 for the policy head, 1 for the value head).
void orthogonal_init(torch::nn::Sequential& net, double hidden_gain, double output_gain);

/// SAC policy: a Gaussian over pre-squash actions z with state-dependent mean and log std, a = tanh(z).
struct SacActorImpl : torch::nn::Module {
  SacActorImpl(int features, int hidden, int actions);
  /// Reparameterised sample a = tanh(mu + sigma eps) in (-1, 1)^A and its log-density log pi(a|s) (N).
  std::pair<torch::Tensor, torch::Tensor> sample(const torch::Tensor& s);
  /// tanh(mu(s)).
  torch::Tensor mean_action(const torch::Tensor& s);

  torch::nn::Sequential trunk{nullptr};
  torch::nn::Linear mean{nullptr}, log_std{nullptr};
};
TORCH_MODULE(SacActor);

/// PPO policy: N(mu(s), diag(exp(2 log_std))) over actions in [-1, 1] units (clipped by the simulator side).
struct PpoActorImpl : torch::nn::Module {
  PpoActorImpl(int features, int hidden, int actions, double initial_log_std);
  torch::Tensor forward(const torch::Tensor& s) { return mean->forward(s); }
  /// log N(a; mu, sigma) summed over action dimensions (N), for the given means.
  torch::Tensor log_prob(const torch::Tensor& mu, const torch::Tensor& a) const;
  /// Entropy of the Gaussian (same for every state), a scalar.
  torch::Tensor entropy() const;

  torch::nn::Sequential mean{nullptr};
  torch::Tensor log_std;
};
TORCH_MODULE(PpoActor);

/// Sets libtorch's intra-op thread count for a scope and restores the previous one: with the OpenMP
/// backend that count is OpenMP's process-wide default, which the rest of the program (rollouts, TTPI)
/// must get back.
class TorchThreads {
 public:
  explicit TorchThreads(int threads) : saved_(torch::get_num_threads()) { torch::set_num_threads(threads); }
  ~TorchThreads() { torch::set_num_threads(saved_); }
  TorchThreads(const TorchThreads&) = delete;
  TorchThreads& operator=(const TorchThreads&) = delete;

 private:
  int saved_;
};

/// Throws std::invalid_argument unless skill is empty or one of skills::skill_names() (what: the caller).
void check_profile_skill(const std::string& what, const std::string& skill);

inline constexpr double kLogSqrt2Pi = 0.91893853320467274178;  // log(sqrt(2 pi))

}  // namespace lsp::trainer::detail

namespace lsp::trainer {

struct RlAgent::Impl {
  Kind kind = Kind::sac;
  detail::StateEncoder encoder;
  ContinuousActions actions;
  /// u = mid + half * a maps network actions a in [-1, 1] to the continuous action box.
  Eigen::RowVectorXd action_mid, action_half;
  double reward_scale = 1.0;
  detail::SacActor sac_actor{nullptr};
  torch::nn::Sequential q1{nullptr}, q2{nullptr};
  detail::PpoActor ppo_actor{nullptr};
  torch::nn::Sequential critic{nullptr};
  RlTrainStats stats;

  Impl(Kind k, const skills::Skill& skill, double reward_scale);
  /// Creates the SAC actor and twin critics (freshly initialised from torch's global generator).
  void build_sac(int hidden);
  /// Creates the PPO actor and critic with Stable-Baselines3's orthogonal initialisation.
  void build_ppo(int hidden, double initial_log_std);
  /// Deterministic network action in [-1, 1] units, (N, A).
  torch::Tensor mean_action(const torch::Tensor& features) const;
  /// Critic value in learning units (scaled rewards), (N).
  torch::Tensor critic_value(const torch::Tensor& features) const;
  /// Network actions a (N, A) in [-1, 1] units -> full skill actions (N x action dims).
  void to_skill_actions(const tt::PointBatch& x, const torch::Tensor& a, tt::PointBatch& cont, tt::PointBatch& full) const;
  /// Every parameter of the networks act() and value() use, in a fixed order (what save_agent writes).
  std::vector<torch::Tensor> parameters() const;
};

}  // namespace lsp::trainer

namespace lsp::trainer::detail {

/// The budget and checkpoints of one training run (RlRunConfig): the training clock (wall or CPU,
/// paused while validating), whether the budget is spent, when the next checkpoint is due, the
/// validation of the deterministic policy there, and a copy of the best networks so far, restored
/// by finish(). SAC and PPO call it from their loops.
class Checkpointer {
 public:
  Checkpointer(const RlRunConfig& config, const skills::Skill& skill, RlAgent::Impl& agent, const RlCheckpointCallback& callback);
  /// Training clock so far, s.
  double clock() const;
  /// True once env_steps or the time budget is used up (stats.time_limited says which).
  bool spent();
  /// True when a checkpoint is due (always false without checkpoints).
  bool due() const;
  /// Validates, calls the callback, keeps a copy of the networks when they are the best so far.
  void checkpoint();
  /// A last checkpoint unless one was just taken, the best networks restored, the clock recorded.
  void finish();

 private:
  double now() const;
  const RlRunConfig& c_;
  const skills::Skill& skill_;
  RlAgent::Impl& m_;
  RlCheckpointCallback callback_;
  tt::PointBatch validation_;
  double start_ = 0.0, paused_ = 0.0;
  int taken_ = 0;
  double best_success_ = -1.0;
  std::vector<torch::Tensor> best_;
};

}  // namespace lsp::trainer::detail
