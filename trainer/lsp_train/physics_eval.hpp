#pragma once
// `lsp-train eval SKILL --physics`: a stored skill's policy run alone in MuJoCo (common/sim) from
// random starts of its state box, beside its rollouts in its own (analytic) model from the same
// starts as staged: the model gap of that skill.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/policy/skill_model.hpp"
#include "common/sim/skill_trial.hpp"

namespace lsp::trainer {

struct PhysicsEvalConfig {
  /// Domain folder whose scene (geometry.json: scene, workspace, physics) the trials run in.
  std::filesystem::path domain;
  int starts = 200;
  std::uint64_t seed = 7;
  /// Starts from the centred fraction of every continuous state axis; (0, 1].
  double start_fraction = 1.0;
  /// Horizon in the skill's steps (the analytic rollout's T; in MuJoCo T x dt simulated seconds).
  int horizon_steps = 300;
};

struct PhysicsEvalResult {
  std::string domain;
  /// Starts wanted, drawn from the skill's box, and those the scene could show (the success rates
  /// are over these; fewer than wanted when kDraws per wanted start were not enough).
  int starts = 0;
  int drawn = 0;
  int staged = 0;
  double analytic_success = 0.0;
  double physics_success = 0.0;
  /// How the MuJoCo segments ended (settled, horizon, fault: ...) -> count.
  std::map<std::string, int> ends;
  /// Staged starts where the analytic model succeeds and MuJoCo does not, and the reverse.
  int analytic_only = 0, physics_only = 0;
  double sim_s = 0.0;
  double seconds = 0.0;
  /// Per staged start: the trial in MuJoCo, and the analytic rollout's success and final state.
  std::vector<sim::TrialOutcome> trials;
  std::vector<bool> analytic_ok;
  tt::PointBatch analytic_final;
};

/// The domain folder under `domains` whose geometry.json has an operator running `skill` (the first
/// in name order); throws std::invalid_argument naming the skill when none does.
std::filesystem::path domain_for_skill(const std::filesystem::path& domains, const std::string& skill);

PhysicsEvalResult physics_eval(const policy::SkillModel& model, const PhysicsEvalConfig& config);

}  // namespace lsp::trainer
