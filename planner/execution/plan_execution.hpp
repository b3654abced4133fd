#pragma once
// Executing a plan in MuJoCo: each step's operator runs its skill's stored TT policy closed-loop on the
// simulated scene (common/sim), from the configuration actually reached, towards the step's planned
// subgoal; after each step, when the observed configuration is off the plan by more than the domain's
// replan_error (physics section), the planner plans again from the observed configuration and the
// symbolic state reached so far (its atoms that follow from the poses re-derived from what is
// observed), and execution goes on with the new plan (up to max_replans new plans).

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/policy/skill_model.hpp"
#include "common/sim/executor.hpp"
#include "planner/core/planner.hpp"

namespace lsp::planner {

struct ExecuteConfig {
  sim::Perturbation perturbation;
  /// New plans adopted at most; 0: replanning off. [0, 20]. An attempt that finds no plan does not
  /// count (execution goes on with the plan it has), but is reported.
  int max_replans = 0;
  /// Longest a skill segment may run, simulated s; (0, 600].
  double horizon_s = 20.0;
  /// Polled every control period: true stops the execution (reported as failure "stopped").
  std::function<bool()> stop;
  /// Planner settings and query options for replans (seed, optimizer, lambda, converge).
  PlannerConfig planner;
};

struct ExecutedStep {
  std::string action;
  std::string skill;
  /// Every segment of the step ended in its skill's success region.
  bool success = false;
  /// Largest final residual of the step's segments (m and rad in one norm).
  double residual = 0.0;
  /// Simulated time of the step (its transfers included), s.
  double duration_s = 0.0;
  /// Distance of the observed configuration from the step's planned subgoal afterwards (object pose,
  /// and hook pose with a tool: position m and rotation angle rad in one norm).
  double off_plan = 0.0;
  /// Which plan the step belongs to: 0 the original, r after the r-th replan.
  int plan = 0;
};

struct ReplanRecord {
  /// Steps executed before it.
  int after_step = 0;
  double off_plan = 0.0;
  /// The new plan's actions (empty: no plan found; execution went on with the old one).
  std::vector<std::string> actions;
};

struct ExecutionResult {
  std::vector<ExecutedStep> steps;
  std::vector<ReplanRecord> replans;
  /// Observed final configuration and its error against the target (scored coordinates).
  Eigen::VectorXd final_configuration;
  double final_error = 0.0;
  /// final_error below the domain's success_error and no failure.
  bool success = false;
  /// "" or why execution stopped early ("fault: ...", "stopped").
  std::string failure;
  double sim_s = 0.0;
  double wall_ms = 0.0;
  std::vector<sim::Sample> samples;
};

/// Executes `solution` (planned for `query`). `models` must hold every skill the plans use; `library`
/// is what replans plan with. Never throws for a physical failure (it is reported); throws
/// std::invalid_argument for a bad perturbation, a missing skill model or a bad physics section.
ExecutionResult execute_plan(const PlanningDomain& domain, const SkillLibrary& library,
                             const std::map<std::string, policy::SkillModel>& models, const PlanQuery& query, const Solution& solution,
                             const ExecuteConfig& config);

/// The configuration vector (planner layout) of what the simulated world shows. With a `reference`
/// (a planned configuration) the object's orientation is written on the face the reference has it lie
/// on — the reference's roll and pitch, yaw its heading there (skills::heading_on_rest) — when it is
/// within `tilt` rad of that: near a side face roll-pitch-yaw split one turn about the vertical between
/// roll and yaw arbitrarily, which the planner's operators (they keep roll and pitch) cannot undo.
Eigen::VectorXd observed_configuration(const DomainGeometry& geometry, const sim::SimWorld& world, const Eigen::VectorXd* reference = nullptr,
                                       double tilt = 0.0);

}  // namespace lsp::planner
