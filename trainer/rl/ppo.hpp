#pragma once
// Proximal Policy Optimization (Schulman et al. 2017) with generalised advantage estimation
// (Schulman et al. 2016, GAE(lambda)), the clipped surrogate objective, a value loss and an entropy
// bonus, minibatch epochs over each batch of parallel rollouts, a diagonal Gaussian policy with a
// state-independent log standard deviation, on the continuous actions of a skill.

#include <string>

#include "common/skills/skill.hpp"
#include "trainer/rl/rl_agent.hpp"

namespace lsp::trainer {

struct PpoConfig : RlRunConfig {
  /// Steps each parallel episode runs per policy iteration (batch = rollout_steps x envs); [1, 1e7].
  int rollout_steps = 128;
  /// Passes over each batch; [1, 1000].
  int epochs = 10;
  /// Transitions per minibatch gradient step; [1, 1e7].
  int minibatch = 64;
  /// GAE lambda; [0, 1].
  double gae_lambda = 0.95;
  /// Clip range epsilon of the probability ratio; (0, 10].
  double clip = 0.2;
  /// Weight of the squared value error in the loss; [0, 1e6].
  double value_coef = 0.5;
  /// Weight of the entropy bonus (0 as Stable-Baselines3 and Schulman et al. on MuJoCo); [0, 1e6].
  double entropy_coef = 0.0;
  /// Global gradient-norm clip per step; (0, 1e6].
  double max_grad_norm = 0.5;
  /// Initial log standard deviation of the policy in [-1, 1] action units; [-20, 2].
  double initial_log_std = 0.0;
};

/// Budgets per profile and skill: "quick" (well under a minute per skill on 2 cores) and "paper" (Stable-Baselines3 defaults the paper used: one environment, 2048 transitions per
/// iteration, horizon 1e4). skill: one of skills::skill_names(), or empty for the generic budget.
/// Throws std::invalid_argument naming the unknown profile or skill and the allowed ones.
PpoConfig ppo_profile(const std::string& profile, const std::string& skill = "");

/// Throws std::invalid_argument naming the field, the bad value and the allowed range.
void validate(const PpoConfig& config);

/// Trains PPO on skill (its continuous actions; see ContinuousActions). Deterministic for a given
/// config; sets torch::manual_seed (global libtorch state) and the libtorch thread count for the run
/// (restored afterwards). Training stops at config.env_steps or config.time_budget; with
/// config.checkpoints the best checkpoint is returned and `callback` sees every one.
RlAgent train_ppo(const skills::Skill& skill, const PpoConfig& config, const RlCheckpointCallback& callback = {});

}  // namespace lsp::trainer
