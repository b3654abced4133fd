#pragma once
// Training skills into the model store: a profile with command-line overrides, TTPI, the evaluation
// of the result, and the atomic write of `DIR/<skill>.h5` (tensors "value" and "advantage" plus the
// metadata common/policy/skill_model.hpp documents). What `lsp-train train` runs.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/policy_evaluation.hpp"
#include "trainer/ttpi/profiles.hpp"
#include "trainer/ttpi/ttpi.hpp"

namespace lsp::trainer {

/// A training request: a profile and the flags that override it (unset = the profile's value).
struct TrainRequest {
  /// Profile name (quick, paper, tiny).
  std::string profile = "quick";
  /// Policy iterations; [1, 100000].
  std::optional<int> iterations;
  /// Seed of every random choice.
  std::optional<std::uint64_t> seed;
  /// TT-cross eps of V and A; > 0.
  std::optional<double> eps;
  /// TT rank bound of V and A; >= 1.
  std::optional<int> rmax;
  /// Nodes of every continuous state axis; [2, 100000].
  std::optional<int> nodes;
  /// Most Bellman backups of V per iteration; [1, 1000].
  std::optional<int> backups;
  /// Policy steps of one backup; [1, 10000].
  std::optional<int> evaluation_steps;
  /// Error-bound tolerance of the policy evaluation, fraction of V's range; [0, 1).
  std::optional<double> evaluation_tolerance;
  /// Iterations without a new best validation success before training stops (0 = never); [0, 100000].
  std::optional<int> patience;
  /// Start V from the value of resting forever instead of 0 (TtpiConfig::rest_start).
  std::optional<bool> rest_start;
  /// Relative SVD rounding of V after each cross; [0, 1).
  std::optional<double> value_round;
  /// Most backups of the final evaluation of the kept policy (0 = none); [0, 100000].
  std::optional<int> final_backups;
  /// Policy steps of one final-evaluation backup; [1, 10000].
  std::optional<int> final_steps;
  /// Beam width of the policy's top-k search; [1, 1000000].
  std::optional<int> top_k;
};

/// The profile for `skill` with the request's overrides applied. Throws std::invalid_argument naming
/// the flag (--profile, --iterations, --eps, --rmax, --nodes), the bad value and the allowed range.
TrainingProfile resolve_profile(const std::string& skill, const TrainRequest& request);

/// What one skill's training produced.
struct TrainOutcome {
  std::string skill;
  std::filesystem::path file;
  /// False when stopped before the first iteration completed (the old file is untouched).
  bool saved = false;
  /// True when stopped early (SIGINT): the model of the last completed iteration was saved.
  bool stopped = false;
  int iterations = 0;
  double train_seconds = 0.0;
  /// Evaluation of the saved model (not run when stopped early).
  std::optional<EvalResult> eval;
  /// Non-empty when this skill reuses another skill's trained tensors (place from pick).
  std::string shared_from;
};

/// The store model of a trained skill: tensors "value" (state grid) and "advantage" (the policy model),
/// metadata: skill_parameters, spaces, dt, gamma, profile, training config, ranks, metrics, seed,
/// version, policy, value_units ("reward"), evaluation (EvalConfig used by `lsp-train eval` by default).
store::Model make_store_model(const skills::Skill& skill, const TrainingProfile& profile, const TtpiResult& result,
                              const std::optional<EvalResult>& eval, double train_seconds);

/// True when two skills have identical dynamics, rewards and grids (parameters equal but for the name).
bool same_dynamics(const skills::Skill& a, const skills::Skill& b);

/// `from` re-labelled for skill `to` (which must have the same dynamics): same tensors, metadata with
/// to's name and parameters and "shared_from" = from.skill.
store::Model share_model(const store::Model& from, const skills::Skill& to);

/// Trains the skills in order and writes each to `dir` (which must exist and be writable). A skill
/// with the same dynamics as one trained earlier in this call reuses its tensors (pick/place).
/// stop_requested is polled after every iteration: when it returns true, training stops, the last
/// completed model is saved (if any) and no further skill is started.
std::vector<TrainOutcome> train_skills(const std::vector<std::string>& skills, const std::filesystem::path& dir,
                                       const TrainRequest& request, const std::function<bool()>& stop_requested = {});

/// A new policy evaluation of a stored model: V^pi of its policy as stored (lookahead on the V it was
/// trained with), from its stored V, with the cross settings it was trained with.
struct ReevaluateRequest {
  /// Most backups; [1, 100000].
  int backups = 1000;
  /// Policy steps of one backup (unset: the model's final evaluation steps, else its evaluation steps); [1, 10000].
  std::optional<int> steps;
  /// Error-bound tolerance, fraction of V's range (unset: the model's); (0, 1).
  std::optional<double> tolerance;
};

struct ReevaluateOutcome {
  std::filesystem::path file;
  int steps = 0;
  EvaluationStats stats;
  /// The stored metrics measured again with the new V (the model's evaluation settings).
  EvalResult eval;
};

/// Throws std::invalid_argument naming the flag (--backups, --steps, --tolerance), value and range.
void validate(const ReevaluateRequest& request);

/// Re-evaluates DIR/SKILL.h5 and rewrites it atomically: tensor "value" replaced, "policy_value" kept
/// (added when missing: the old "value"), metadata "final_evaluation", ranks and metrics updated.
/// Throws std::invalid_argument naming the flag (--backups, --steps, --tolerance) for a bad request and
/// store::StoreError for a missing or invalid model.
ReevaluateOutcome reevaluate_skill(const std::filesystem::path& dir, const std::string& skill, const ReevaluateRequest& request);

}  // namespace lsp::trainer
