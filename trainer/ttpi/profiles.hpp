#pragma once
// Training profiles: per skill, the grid resolution (skill overrides), the TTPI settings and the
// evaluation settings that `lsp-train train --profile NAME` uses. "paper" aims at the paper's Table I
// numbers, "quick" trains the whole library in a few minutes, "tiny" is a smoke test (seconds).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/ttpi.hpp"

namespace lsp::trainer {

struct TrainingProfile {
  /// Profile name: one of profile_names().
  std::string name;
  /// Skill the profile is for.
  std::string skill;
  /// Overrides passed to make_skill (grid node counts), in the format of Skill::parameters().
  nlohmann::json skill_overrides = nlohmann::json::object();
  TtpiConfig ttpi{};
  /// Evaluation after training (metrics stored with the model) and the defaults of `lsp-train eval`.
  EvalConfig eval{};
};

/// "quick", "paper", "tiny".
std::vector<std::string> profile_names();

/// The profile for a skill. Throws std::invalid_argument naming the unknown profile or skill and the
/// allowed names.
TrainingProfile make_profile(const std::string& profile, const std::string& skill);

/// Sets the node count of every continuous state axis of the skill to `nodes` (>= 2) in the overrides.
void set_state_nodes(TrainingProfile& p, int nodes);

nlohmann::json to_json(const tt::CrossOptions& o);
/// Reads the fields to_json(tt::CrossOptions) writes (missing ones keep the defaults); throws
/// std::invalid_argument naming NAME.KEY for a bad or unknown field.
tt::CrossOptions cross_options_from_json(const nlohmann::json& j, const std::string& name);
nlohmann::json to_json(const TtpiConfig& c);
nlohmann::json to_json(const EvalConfig& c);
/// Reads the fields to_json(EvalConfig) writes; missing fields keep the values of `defaults`.
EvalConfig eval_config_from_json(const nlohmann::json& j, EvalConfig defaults = {});

}  // namespace lsp::trainer
