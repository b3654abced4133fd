#pragma once
// RlAgent: a trained SAC or PPO baseline on a skill: a deterministic policy (the mean action) and a
// critic V, both batched, plus what training cost. The networks (libtorch) sit behind a pimpl so that
// only lsp_rl's own .cpp files include torch.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"
#include "trainer/ttpi/metrics.hpp"

namespace lsp::trainer {

/// Settings shared by SAC and PPO. The discount is the skill's gamma() (0.99, paper Sec. V-A), so the
/// critics estimate the same discounted return Rc that Table I compares against.
struct RlRunConfig {
  /// Training budget: environment transitions summed over the parallel episodes, rounded up to a
  /// multiple of envs; [1, 1e10].
  std::int64_t env_steps = 20000;
  /// Training budget on the training clock, s: training stops at whichever of env_steps and this
  /// comes first (0 = no time budget); [0, 1e8]. The clock leaves out checkpoint validation.
  double time_budget = 0.0;
  /// The training clock: false = wall time, true = the CPU time of this process (all its threads),
  /// which a shared machine does not stretch. Either way checkpoint validation is not counted.
  bool cpu_clock = false;
  /// Checkpoints spread evenly over the budget (over time_budget when set, else over env_steps), the
  /// last one at the end. At each, the deterministic policy is rolled out from validation_starts
  /// states and its success rate recorded; the agent returned is the checkpoint with the best
  /// validation success (ties: the later one). 0: no checkpoints, the last networks are returned;
  /// [0, 100000].
  int checkpoints = 0;
  /// Validation starts of every checkpoint, drawn once from the seed, uniform over the whole state box
  /// (0: checkpoints only call the callback, the last one is kept); [0, 1e6].
  int validation_starts = 64;
  /// Horizon of the validation rollouts, steps; [1, 1e7].
  int validation_horizon = 200;
  /// Episodes simulated in parallel through one batched Skill::step call per time step; [1, 65536].
  int envs = 16;
  /// Episode length in steps; episodes start at uniform random states of the whole state box and are
  /// truncated (not terminated) at the horizon, so the critics bootstrap there; [1, 1e8].
  int horizon = 250;
  /// Width of each of the two hidden layers of every network (paper: MLP 32 x 32); [1, 4096].
  int hidden = 32;
  /// Adam learning rate of every network (paper: 1e-3); (0, 1].
  double learning_rate = 1e-3;
  /// Rewards are multiplied by this for learning; critics are reported back in reward units; (0, 1e6].
  double reward_scale = 1.0;
  /// Seed of torch::manual_seed (network initialisation, action noise) and of the std::mt19937_64 that
  /// draws start states, replay samples and minibatches.
  std::uint64_t seed = 1;
  /// libtorch intra-op threads during training (the previous count is restored afterwards); [1, 256].
  int threads = 1;
};

/// One checkpoint of a training run.
struct RlCheckpoint {
  /// Training clock (RlRunConfig::cpu_clock), s.
  double clock_seconds = 0.0;
  std::int64_t env_steps = 0;
  std::int64_t gradient_steps = 0;
  /// Success rate over the validation starts (NaN without validation starts).
  double validation_success = 0.0;
};

/// What training did and cost.
struct RlTrainStats {
  /// Wall time of train_sac / train_ppo, s.
  double train_seconds = 0.0;
  /// Environment transitions simulated.
  std::int64_t env_steps = 0;
  /// Gradient steps taken (SAC: critic/actor/temperature updates; PPO: minibatch updates).
  std::int64_t gradient_steps = 0;
  /// Mean discounted return (reward units) of each batch of `envs` training episodes, in order.
  /// Episodes cut short by the budget are not included.
  std::vector<double> episode_returns;
  /// SAC: final entropy temperature alpha; PPO: final mean policy standard deviation (in [-1, 1] units).
  double final_exploration = 0.0;
  /// The training clock at the end (RlRunConfig::cpu_clock says which clock), s; no validation in it.
  double clock_seconds = 0.0;
  /// Wall time spent validating and in the checkpoint callback, s (in train_seconds, not in clock_seconds).
  double checkpoint_seconds = 0.0;
  /// True when the time budget ended training (false: env_steps did).
  bool time_limited = false;
  /// Every checkpoint in order.
  std::vector<RlCheckpoint> checkpoints;
  /// Index into checkpoints of the networks returned (-1 without checkpoints: the last networks).
  int best_checkpoint = -1;
};

/// Called at every checkpoint with the networks of that moment as a deterministic policy and a
/// critic (reward units); both are valid during the call only. Its time is not charged to the budget.
using RlCheckpointCallback = std::function<void(const RlCheckpoint&, const policy::PolicyFunction&, const ValueFunction&)>;

class RlAgent {
 public:
  enum class Kind { sac, ppo };
  struct Impl;

  RlAgent();
  explicit RlAgent(std::unique_ptr<Impl> impl);
  ~RlAgent();
  RlAgent(RlAgent&&) noexcept;
  RlAgent& operator=(RlAgent&&) noexcept;
  RlAgent(const RlAgent&) = delete;
  RlAgent& operator=(const RlAgent&) = delete;

  /// False for a default-constructed agent.
  bool trained() const { return impl_ != nullptr; }
  Kind kind() const;
  /// "sac" or "ppo".
  std::string name() const;

  /// Deterministic actions (the policy's mean, squashed or clipped into the action box) at states
  /// x (N x state dims), as full skill actions (N x action dims, categorical columns fixed as
  /// ContinuousActions does). Thread-safe (const, no gradients recorded).
  void act(const tt::PointBatch& x, tt::PointBatch& u) const;
  /// Critic value at x, reward units (sum of gamma^t r). SAC: V(s) = min(Q1, Q2)(s, mu(s)) at the
  /// deterministic action mu(s) that act() returns (the policy that is rolled out in Table I), without
  /// the -alpha log pi term of the soft value; the soft Q still holds the entropy bonus of later steps,
  /// about alpha x entropy / (1 - gamma), small once alpha has decayed (stats().final_exploration).
  /// PPO: the learned state-value network (of the stochastic training policy). Thread-safe.
  Eigen::VectorXd value(const tt::PointBatch& x) const;
  /// act() as a PolicyFunction; it refers to this agent's networks: keep the agent (or the agent it is
  /// moved into) alive while the function is used.
  policy::PolicyFunction policy_function() const;

  const RlTrainStats& stats() const;

 private:
  friend void save_agent(const RlAgent& agent, const std::filesystem::path& file);
  const Impl& impl() const;
  std::unique_ptr<Impl> impl_;
};

/// Writes the agent's networks (every parameter, libtorch archive) to `file`. Throws std::runtime_error
/// naming the file.
void save_agent(const RlAgent& agent, const std::filesystem::path& file);
/// An agent for `skill` with the networks save_agent wrote; kind and hidden must be those of the
/// saved run. Throws std::runtime_error naming the file when it cannot be read or does not match.
RlAgent load_agent(const skills::Skill& skill, RlAgent::Kind kind, int hidden, double reward_scale, const std::filesystem::path& file);

/// Table I metrics of an agent, computed exactly as trainer::evaluate does for TTPI (same starts and
/// pairs for the same config.seed, same rollouts), with agent.value() as V.
EvalResult evaluate_agent(const skills::Skill& skill, const RlAgent& agent, const EvalConfig& config);

/// Throws std::invalid_argument naming the field, the bad value and the allowed range.
void validate(const RlRunConfig& config);

}  // namespace lsp::trainer
