#pragma once
// SkillModel: a trained skill as the store holds it, rebuilt for use: the skill simulator (from the
// stored parameters), its value function V over the state grid and its TT policy. What the planner
// loads to score subgoals (V) and to verify plans (rollouts of the policy).
//
// Store contract (written by lsp-train, see trainer/ttpi/skill_store.hpp): tensors "value" (state grid)
// and "advantage" (state x action grid, the policy model as used at query time: shifted positive and
// right-orthogonalised), optionally "policy_value" (the V the policy's lookahead uses, when it is not
// "value": the policy was evaluated once more after training); metadata keys "skill_parameters" (Skill::parameters()), "policy" {"top_k", "refine"},
// "value_units" = "reward" (V is the discounted return of paper Eq. 14 in the skill's reward units, so
// every consumer can sum values of different skills as they are), plus training config and metrics.

#include <filesystem>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::policy {

struct SkillModel {
  std::unique_ptr<skills::Skill> skill;
  /// V over skill->state_grid(): the discounted return of the policy (paper Eq. 14), reward units.
  tt::TensorTrain value;
  /// The V the policy's lookahead uses (tensor "policy_value"; "value" when the store has none).
  tt::TensorTrain policy_value;
  TtPolicy policy;
  nlohmann::json metadata;

  /// V at continuous states (N x state dims), interpolated, clamped to the box.
  Eigen::VectorXd value_at(const tt::PointBatch& x) const { return value.eval(skill->state_grid(), x); }
  /// The policy as trained: refined by one-step lookahead with this skill and V when the model says so
  /// (metadata policy.refine), among the steps `admissible` allows (Lookahead::admissible; empty: all).
  /// Refers to this object: keep it alive and in place while using it.
  PolicyFunction policy_function(decltype(Lookahead::admissible) admissible = {}) const {
    return policy.function({skill.get(), &policy_value, std::move(admissible)});
  }
};

/// Rebuilds a SkillModel from a loaded store model. Throws store::StoreError naming the skill and the
/// problem when metadata is missing, V is not in reward units (store::require_reward_values) or the stored grids differ from the rebuilt skill's grids.
SkillModel skill_model_from(const store::Model& model);

/// load_skill(dir, skill, {"value", "advantage"}) then skill_model_from().
SkillModel load_skill_model(const std::filesystem::path& dir, const std::string& skill);

}  // namespace lsp::policy
