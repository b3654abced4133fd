#include "trainer/ttpi/profiles.hpp"

#include <stdexcept>

#include "common/base/text.hpp"
#include "common/skills/registry.hpp"
#include "common/skills/skill.hpp"

namespace lsp::trainer {
namespace {

// The settings per (profile, skill) are the skill records' training entries (common/skills/records.cpp);
// the measurements behind them: docs/decisions/training-profiles.md and docs/decisions/values.md.

nlohmann::json nodes_overrides(const std::string& skill, int state_nodes, int action_nodes) {
  const auto probe = skills::make_skill(skill);
  nlohmann::json o = nlohmann::json::object();
  for (const auto& a : probe->state_grid().axes())
    if (!a.is_categorical()) o["state_grid"][a.name()] = {{"nodes", state_nodes}};
  for (const auto& a : probe->action_grid().axes())
    if (!a.is_categorical()) o["action_grid"][a.name()] = {{"nodes", action_nodes}};
  return o;
}

}  // namespace

std::vector<std::string> profile_names() { return {"quick", "paper", "tiny"}; }

TrainingProfile make_profile(const std::string& profile, const std::string& skill) {
  bool known = false;
  for (const auto& n : profile_names()) known = known || n == profile;
  if (!known) throw std::invalid_argument("unknown profile '" + profile + "'; allowed: quick, paper, tiny");
  const skills::SkillRecord& record = skills::skill_record(skill);
  const auto entry = record.training.find(profile);
  if (entry == record.training.end()) {
    std::vector<std::string> has;
    for (const auto& [name, e] : record.training) has.push_back(name);
    throw std::invalid_argument("skill '" + skill + "' has no '" + profile + "' training profile; it has: " + join(has));
  }
  const skills::TrainingEntry& s = entry->second;
  TrainingProfile p;
  p.name = profile;
  p.skill = skill;
  p.skill_overrides = nodes_overrides(skill, s.state_nodes, s.action_nodes);
  p.skill_overrides.merge_patch(s.skill_overrides);
  TtpiConfig& t = p.ttpi;
  t.iterations = s.iterations;
  t.value_backups = s.backups;
  t.value_cross.eps = s.eps_v;
  t.value_cross.rmax = s.rmax_v;
  t.value_cross.max_sweeps = s.sweeps;
  t.advantage_cross.eps = s.eps_a;
  t.advantage_cross.rmax = s.rmax_a;
  t.advantage_cross.max_sweeps = s.sweeps;
  t.policy.top_k = s.top_k;
  t.evaluation_tolerance = s.evaluation_tolerance;
  t.final_evaluation_backups = s.final_backups;
  t.final_evaluation_steps = s.final_steps;
  if (s.value_round) t.value_round = *s.value_round;
  if (s.value_rank) t.value_rank = *s.value_rank;
  if (s.stop_patience) t.stop_patience = *s.stop_patience;
  t.rest_start = s.rest_start;
  t.validation_starts = s.validation_starts;
  t.validation_rollout.steps = s.horizon;
  p.eval.starts = s.eval_starts;
  p.eval.pairs = s.eval_starts;
  p.eval.rollout.steps = s.horizon;
  return p;
}

void set_state_nodes(TrainingProfile& p, int nodes) {
  check_range("nodes", nodes, 2, 100000);
  const auto probe = skills::make_skill(p.skill);
  for (const auto& a : probe->state_grid().axes())
    if (!a.is_categorical()) p.skill_overrides["state_grid"][a.name()] = {{"nodes", nodes}};
}

nlohmann::json to_json(const tt::CrossOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  write_fields(tt::cross_option_fields(), o, j);
  return j;
}

tt::CrossOptions cross_options_from_json(const nlohmann::json& j, const std::string& name) {
  return read_fields(tt::cross_option_fields(), j, name, tt::CrossOptions{});
}

nlohmann::json to_json(const TtpiConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  write_fields(ttpi_fields(), c, j);
  j["value_cross"] = to_json(c.value_cross);
  j["advantage_cross"] = to_json(c.advantage_cross);
  j["top_k"] = c.policy.top_k;
  j["refine"] = c.policy.refine;
  j["shift_margin"] = c.policy.shift_margin;
  j["validation_steps"] = c.validation_rollout.steps;
  j["seed"] = c.seed;
  return j;
}

nlohmann::json to_json(const EvalConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  write_fields(eval_fields(), c, j);
  j["horizon_steps"] = c.rollout.steps;
  j["seed"] = c.seed;
  return j;
}

EvalConfig eval_config_from_json(const nlohmann::json& j, EvalConfig d) {
  if (!j.is_object()) return d;
  nlohmann::json fields = j;
  d.rollout.steps = j.value("horizon_steps", d.rollout.steps);
  d.seed = j.value("seed", d.seed);
  fields.erase("horizon_steps");
  fields.erase("seed");
  return read_fields(eval_fields(), fields, "evaluation", d);
}

}  // namespace lsp::trainer
