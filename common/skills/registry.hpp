#pragma once
// The skill registry: one record per skill, the single place that says what a skill means outside its
// MDP — how to build it, what its state columns are, its frame maps Γ/Φ, its residual, how many
// long-horizon degrees of freedom it moves, how it trains. Every consumer (trainer, planner,
// verification, benchmarks) asks the record; an unknown skill is an error, never a default.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"

namespace lsp::skills {

/// One training profile's settings for a skill (what `lsp-train train --profile P` uses).
struct TrainingEntry {
  int state_nodes = 21;   ///< every continuous state axis
  int action_nodes = 3;   ///< every continuous action axis
  int iterations = 10;    ///< policy iterations
  int backups = 1;        ///< Bellman backups of V per iteration
  double eps_v = 1e-3, eps_a = 1e-3;  ///< TT-cross eps of V and A
  int rmax_v = 30, rmax_a = 30;       ///< TT rank bounds of V and A
  int sweeps = 4;         ///< TT-cross max_sweeps
  int top_k = 10;         ///< beam width of the policy's top-k search
  int horizon = 300;      ///< rollout steps (validation and evaluation)
  int validation_starts = 64;
  int eval_starts = 200;  ///< evaluation after training (stored metrics)
  /// Policy evaluation: an iteration's backups stop once the bound on |V - V^pi| is at most this
  /// fraction of V's range (0: always `backups` backups); [0, 1).
  double evaluation_tolerance = 0.0;
  /// Final evaluation of the kept policy: most backups (0 = none) of final_steps steps each.
  int final_backups = 0;
  int final_steps = 64;
  /// Unset: the TTPI defaults (value_rank: no cap).
  std::optional<double> value_round;
  std::optional<int> value_rank;
  std::optional<int> stop_patience;
  /// Start V from the value of resting forever instead of 0 (TtpiConfig::rest_start).
  bool rest_start = false;
  /// Extra skill overrides merged over the node counts (format of Skill::parameters()).
  nlohmann::json skill_overrides = nlohmann::json::object();
};

/// Γ or Φ of one row: `in` and `goal` world (or skill) coordinates, `out` the mapped row.
using RowMap = std::function<void(const double* in, const double* goal, double* out)>;

struct SkillRecord {
  std::string name;
  /// Builds the MDP; overrides in the format of Skill::parameters().
  std::function<std::unique_ptr<Skill>(const nlohmann::json& overrides)> make;

  /// Skill-state size (the value grid's dimensions) and the long-horizon degrees of freedom Γ/Φ act on.
  int state_dims = 0;
  int world_dims = 0;
  /// Skill-state columns that are positions (m; a disturbance pushes along them) and angles (wrapped).
  std::vector<int> position_columns;
  std::vector<int> angle_columns;
  /// Columns observed from the world (observation noise applies); the others are set by the planner
  /// (push face and pusher gap, pivot goal).
  std::vector<int> observed_columns;
  /// Column holding the goal the other regulated columns are driven to (pivot: beta_goal); -1 when
  /// the goal is the origin of the skill frame.
  int goal_column = -1;
  /// Distance of a final skill state from the skill's goal.
  std::function<double(const Eigen::RowVectorXd& state)> residual;

  /// Γ (world start, world goal -> skill state; world_dims -> state_dims) and Φ (skill state, world
  /// goal -> world; state_dims -> world_dims), one row at a time: the planner calls them per sample.
  RowMap gamma;
  RowMap phi;
  /// Columns of the skill state Γ does not fix, set by the planner from the end effector (push: the
  /// pusher's gap, position along the face and face); empty for most skills.
  std::vector<int> contact_columns;

  /// How execution in a simulator observes and commands the skill: the name of an execution mapping
  /// (common/sim/skill_execution.hpp: observed scene -> skill state, action -> hand command); a new
  /// skill that moves like an existing one names that one's mapping. Empty: it cannot be executed.
  std::string execution;
  /// Executed holding the object (place carries what pick took): a trial of the skill alone in a
  /// simulator (lsp-train eval --physics) starts with the object between the pads.
  bool execution_holds_object = false;

  /// Training settings per profile name (tiny, quick, paper).
  std::map<std::string, TrainingEntry> training;
};

/// The record of `name`. Throws std::invalid_argument("unknown skill 'NAME'; allowed: ...").
const SkillRecord& skill_record(const std::string& name);
/// Adds a record (a test may register a skill of its own); skill_names() and make_skill() (skill.hpp)
/// then know it. Throws std::invalid_argument when the name
/// is empty or taken, or make/gamma/phi/residual is missing.
void register_skill(SkillRecord record);

/// sqrt(sum over `columns` of v^2), angles among them wrapped: the residual of a skill that
/// regulates those columns to zero.
double regulated_residual(const Eigen::RowVectorXd& state, const std::vector<int>& columns, const std::vector<int>& angles);

}  // namespace lsp::skills
