#pragma once
// The plan request and result as JSON (what the daemon's `plan` method serves). Request fields:
//   domain (string, required); initial {object[6], end_effector[6], tool[3] (PM)} (each part optional,
//   default from geometry.json); target {object[6], end_effector[6], tool[3]} (at least one part; every
//   given entry is scored, a null entry is not); symbolic_init [atoms] (default: the problem's init);
//   (with `initial` and a domain start.json, the geometric atoms are derived from the poses: symbolic_start.hpp);
//   symbolic_goal [literals]; mode "lsp" | "stap" (default: stap when symbolic_goal is given, else lsp);
//   solutions [1, 100] = 5; max_iterations [1, 1e6] = 100; seed >= 0 = 0; deadline_ms > 0;
//   optimizer cem-md | shooting | ttgo = cem-md; lambda >= 0 = 100; verify (bool) = false;
//   converge (bool) = true: false returns the first subgoals within 0.01 of the target (PlanQuery::converge);
//   explain (bool) = false: add "explanation" (explanation.hpp) even when solutions were found.
//   progress (bool) = false: report each new solution and each improvement as it happens (serve_plan).
// Poses are (x, y, z, roll, pitch, yaw) in m and rad, the tool (x, y, yaw).
// Result: {solutions: [{skeleton, actions, subgoals: [{object, end_effector, tool}], values,
//   objective, final_error, violation, verified}], stats: {iterations, optimizer_calls, screened,
//   optimizer_ms, approximation_ms, inference_ms, elapsed_ms, first_solution_ms, status},
//   symbolic_init: {source, atoms, facts} (symbolic_start_json), explanation (no solution, or explain)}.

#include <map>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/core/planner.hpp"

namespace lsp::planner {

/// A request the caller got wrong: `field` is the JSON path of the offending entry ("target.object[2]").
class RequestError : public std::invalid_argument {
 public:
  RequestError(std::string field, const std::string& what) : std::invalid_argument(field + ": " + what), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A JSON number of a request inside [lo, hi] ((lo, hi] when lo_open). Throws RequestError(field,
/// "expected a number, got V") or RequestError(field, "V is outside [LO, HI]").
double request_number(const nlohmann::json& v, const std::string& field, double lo, double hi, bool lo_open = false);

/// A request that is fine but cannot be served by what is loaded (a skill of the domain has no model
/// in the store): the server's state, not the caller's mistake.
class Unavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The caller's stop callback fired before the work was done; there is no partial result.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parsed, validated request: the domain it names and the query.
struct ParsedRequest {
  const PlanningDomain* domain = nullptr;
  PlanQuery query;
  bool verify = false;
  bool explain = false;
  /// Where query.symbolic_init came from: "request" (symbolic_init), "geometry" (derived from
  /// `initial`: start_facts), "problem" (problem.pddl's :init).
  std::string symbolic_source = "problem";
  std::vector<StartFact> start_facts;
  bool progress = false;
};

/// Validates and converts a request. Throws RequestError naming the field: unknown field or domain,
/// wrong types or vector lengths, non-finite numbers, a target or initial configuration outside the
/// domain's workspace, unparsable or unknown symbolic atoms, out-of-range options.
ParsedRequest parse_plan_request(const nlohmann::json& request, const std::map<std::string, PlanningDomain>& domains);

/// {source, atoms: the start's true atoms, facts: [{atom, holds, reason}] (derived only)}.
nlohmann::json symbolic_start_json(const ParsedRequest& r);

/// A configuration as {object, end_effector[, tool]}.
nlohmann::json configuration_to_json(const Eigen::VectorXd& x, const DomainGeometry& g);
nlohmann::json solution_to_json(const Solution& s, const DomainGeometry& g);
nlohmann::json result_to_json(const PlanResult& r, const DomainGeometry& g);

}  // namespace lsp::planner
