#include "common/policy/skill_model.hpp"

#include <cmath>
#include <stdexcept>

#include "common/store/value_units.hpp"

namespace lsp::policy {
namespace {

[[noreturn]] void fail(const std::string& skill, const std::string& what) {
  throw store::StoreError("model '" + skill + "': " + what);
}

}  // namespace

SkillModel skill_model_from(const store::Model& m) {
  store::require_reward_values(m);
  const nlohmann::json& meta = m.metadata;
  if (!meta.contains("skill_parameters") || !meta["skill_parameters"].is_object())
    fail(m.skill, "metadata has no object 'skill_parameters' (the simulator cannot be rebuilt)");
  SkillModel out;
  try {
    out.skill = skills::make_skill(m.skill, meta["skill_parameters"]);
  } catch (const std::invalid_argument& e) {
    fail(m.skill, std::string("metadata 'skill_parameters' do not rebuild the skill: ") + e.what());
  }
  const store::NamedTT& v = m.tensor("value");
  const store::NamedTT& a = m.tensor("advantage");
  if (!(v.grid == out.skill->state_grid())) fail(m.skill, "tensor 'value' grid differs from the skill's state grid");
  if (!(a.grid == out.skill->state_grid().concat(out.skill->action_grid())))
    fail(m.skill, "tensor 'advantage' grid differs from the skill's state x action grid");
  TtPolicyConfig pc;
  if (meta.contains("policy") && meta["policy"].contains("top_k")) pc.top_k = meta["policy"]["top_k"].get<int>();
  // Models written before refinement existed were used without it.
  pc.refine = meta.contains("policy") && meta["policy"].value("refine", false);
  try {
    out.policy = TtPolicy(a.tt, out.skill->state_grid(), out.skill->action_grid(), pc);
  } catch (const std::invalid_argument& e) {
    fail(m.skill, std::string("tensor 'advantage' is not a usable policy model: ") + e.what());
  }
  out.value = v.tt;
  out.policy_value = v.tt;
  if (m.tensors.count("policy_value")) {
    const store::NamedTT& pv = m.tensor("policy_value");
    if (!(pv.grid == out.skill->state_grid())) fail(m.skill, "tensor 'policy_value' grid differs from the skill's state grid");
    out.policy_value = pv.tt;
  }
  out.metadata = meta;
  return out;
}

SkillModel load_skill_model(const std::filesystem::path& dir, const std::string& skill) {
  return skill_model_from(store::load_skill(dir, skill, {"value", "advantage"}));
}

}  // namespace lsp::policy
