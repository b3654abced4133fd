#pragma once
// Soft Actor-Critic (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications"): twin Q
// networks with Polyak-averaged targets, a tanh-squashed Gaussian policy with the change-of-variables
// log-probability correction, and automatic entropy-temperature tuning, on the continuous actions of
// a skill (ContinuousActions), with batched parallel episodes.

#include <cstdint>
#include <string>

#include "common/skills/skill.hpp"
#include "trainer/rl/rl_agent.hpp"

namespace lsp::trainer {

struct SacConfig : RlRunConfig {
  /// Replay buffer capacity, transitions (oldest overwritten); [1, 1e8].
  std::int64_t buffer_size = 1000000;
  /// Transitions per gradient step; [1, 1e6].
  int batch_size = 256;
  /// Transitions collected with uniform random actions before learning starts; [0, 1e10].
  std::int64_t learning_starts = 1000;
  /// Gradient steps per environment transition (Haarnoja et al. and Stable-Baselines3: 1; the default
  /// trades sample efficiency for wall time, the "paper" profile uses 1); (0, 1e3].
  double replay_ratio = 0.25;
  /// Polyak coefficient of the target networks: target <- (1 - tau) target + tau online; (0, 1].
  double tau = 0.005;
  /// Initial entropy temperature alpha; (0, 1e6].
  double initial_alpha = 1.0;
  /// Target entropy per action, nats per dimension: target = this x action dims (Haarnoja: -1); [-1e3, 1e3].
  double target_entropy_per_dim = -1.0;
};

/// Budgets per profile and skill: "quick" (about a minute per skill on 2 cores, for `lsp-bench skills
/// --profile quick`; more steps for the 6-D pick/place) and "paper" (Stable-Baselines3
/// defaults the paper used: one environment, replay ratio 1, horizon 1e4). skill: one of
/// skills::skill_names(), or empty for the generic budget. Throws std::invalid_argument naming the
/// unknown profile or skill and the allowed ones.
SacConfig sac_profile(const std::string& profile, const std::string& skill = "");

/// Throws std::invalid_argument naming the field, the bad value and the allowed range.
void validate(const SacConfig& config);

/// Trains SAC on skill (its continuous actions; see ContinuousActions). Deterministic for a given
/// config (seeded; threads = 1 gives bitwise-reproducible runs). Sets torch::manual_seed (global
/// libtorch state) and the libtorch thread count for the run (restored afterwards). Training stops at
/// config.env_steps or config.time_budget; with config.checkpoints the best checkpoint is returned and
/// `callback` sees every one.
RlAgent train_sac(const skills::Skill& skill, const SacConfig& config, const RlCheckpointCallback& callback = {});

}  // namespace lsp::trainer
