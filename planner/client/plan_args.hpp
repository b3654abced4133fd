#pragma once
// PlanArgs: the flags of `lsp-plan plan` and `lsp-plan verify`, and the plan request (planner/core/
// request.hpp) they stand for. Poses are comma-separated numbers in m and rad; an angle may be written
// like the domain files write it ("pi/2", "-3pi/4"), and "_" leaves a target entry unscored.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace lsp::planner {

struct PlanArgs {
  /// Domain name as the daemon lists it (npm, ppm, pm); required.
  std::string domain;
  /// Target object pose "x,y,z,roll,pitch,yaw" (m, rad; "_" = not scored); required unless target_tool is set.
  std::string target;
  /// Target tool pose "x,y,yaw" (m, rad; "_" = not scored); only for domains with a tool (pm).
  std::string target_tool;
  /// Initial object pose "x,y,z,roll,pitch,yaw" (m, rad); empty: the domain's geometry.json.
  std::string initial;
  /// Initial end-effector pose "x,y,z,roll,pitch,yaw" (m, rad); empty: the domain's.
  std::string initial_ee;
  /// Initial tool pose "x,y,yaw" (m, rad); empty: the domain's.
  std::string initial_tool;
  /// Solutions to return, [1, 100]; unset: the daemon's default (5).
  std::optional<int> solutions;
  /// MCTS iterations, [1, 1000000]; unset: the daemon's default (100).
  std::optional<int> max_iterations;
  /// Seed of every random choice of the planner (and of verify's observation noise), >= 0; unset: 0.
  std::optional<long long> seed;
  /// Optimiser: cem-md, shooting or ttgo; empty: the daemon's default (cem-md).
  std::string optimizer;
  /// Planning deadline, ms, (0, 3600000]; unset: the daemon's --default-deadline-ms.
  std::optional<double> deadline_ms;
  /// Ask the daemon to verify every solution by policy rollouts (the "verified" column).
  bool verify = false;
  /// Return the first subgoals that reach the target (within 0.01) instead of the converged ones.
  bool no_converge = false;
  /// Ask for the explanation (per skeleton family: reached, missed or screened out, and why) even
  /// when solutions were found; without it only a plan with no solution is explained.
  bool explain = false;
};

/// `count` comma-separated numbers as a JSON array; "_" becomes null when allow_unscored. Throws
/// std::invalid_argument with one line naming `flag` and the allowed form.
nlohmann::json parse_pose(const std::string& text, int count, const std::string& flag, const std::string& form,
                          bool allow_unscored);

/// The `plan` request for `args`: {domain, target, initial?, solutions?, ...}. Throws
/// std::invalid_argument naming the flag (bad pose, no target, out-of-range option).
nlohmann::json plan_request(const PlanArgs& args);

/// The whole initial configuration {object, end_effector[, tool]} as numbers: the domain's
/// (geometry.json "initial"), overridden by the parts the request gives. Throws std::invalid_argument
/// naming the entry that is not a number.
nlohmann::json initial_configuration(const nlohmann::json& geometry, const nlohmann::json& request);

/// The skill an operator runs (geometry.json "operators".<action>."skill"), "?" if the geometry lacks it.
std::string skill_of(const nlohmann::json& geometry, const std::string& action);

}  // namespace lsp::planner
