#pragma once
// PlanService: what a server needs to answer `plan` and `verify` — the planning domains (PDDL task and
// geometry), the skill library (value functions) and the skill models rebuilt for rollouts — built once
// from loaded store models and domain directories, then used read-only by concurrent requests.

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/policy/skill_model.hpp"
#include "common/store/model_store.hpp"
#include "planner/core/planner.hpp"
#include "planner/core/request.hpp"
#include "planner/core/value_rounding.hpp"

namespace lsp::planner {

struct PlanService {
  std::map<std::string, PlanningDomain> domains;
  SkillLibrary library;
  /// Skills whose simulator and TT policy could be rebuilt (needs the trainer's metadata).
  std::map<std::string, policy::SkillModel> models;
  /// "what: why" for each domain or model that could not be used.
  std::vector<std::string> skipped;
  /// Per skill in `library`: how its value function was rounded for planning (value_rounding.hpp).
  std::map<std::string, ValueRounding> value_rounding;
  /// Optimiser name -> overrides of its config fields (make_optimizer) for every plan that uses it.
  nlohmann::json optimizer_options = nlohmann::json::object();
};

/// Checks `options` (optimiser name -> config overrides) by building each optimiser; throws
/// std::invalid_argument naming the optimiser, field, value and allowed range.
void check_optimizer_options(const nlohmann::json& options);

/// Builds the service: every model whose V is in reward units (store/value_units.hpp) goes into the
/// library, its V rounded to `value_round` (relative accuracy, [0, 1), 0 = as stored; the policies in
/// `models` keep the stored tensors), and into `models` when a policy can be rebuilt from it; every
/// directory with domain.pddl, problem.pddl and geometry.json becomes a domain. Failures of models and
/// domains are listed in `skipped`, never thrown; bad `optimizer_options` (the caller's configuration)
/// throw std::invalid_argument (check_optimizer_options).
std::shared_ptr<const PlanService> make_plan_service(const std::vector<store::Model>& models,
                                                     const std::vector<std::filesystem::path>& domain_dirs, double value_round = 0.0,
                                                     const nlohmann::json& optimizer_options = nlohmann::json::object());

/// The skills of `domain` that have no model in the service's library, sorted; empty when it can be
/// planned in.
std::vector<std::string> missing_skills(const PlanService& service, const std::string& domain);

/// The `plan` method: a request as in request.hpp; `stop` is polled between search steps;
/// remaining_ms (> 0) caps deadline_ms. Each solution also carries "z" (its decision vector) for
/// `verify`. With "verify": true every solution is verified when the models of all its skills are
/// loaded ("verified" stays null otherwise). Throws RequestError naming the field, or Unavailable
/// when a skill of the domain has no model loaded.
/// With "progress": true, `progress` (if set) is called on the planning thread with
/// {"event": "solution" | "improved", "elapsed_ms", "solution": {... as in the result, with "z"}} for
/// each new solution and each improvement of one, before serve_plan returns.
nlohmann::json serve_plan(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop = {},
                          double remaining_ms = 0.0, const std::function<void(const nlohmann::json&)>& progress = {});

/// The `verify` method: {domain, initial?, target, actions: [...], z: [...], steps?, observation_noise?,
/// disturbance_step?, disturbance_m?, seed?} (as a plan solution returns them) -> {steps: [{action,
/// skill, success, residual}], final_error, verified}; steps is at most max_verify_steps. `stop` is
/// polled between chunks of simulation steps. Throws RequestError naming the field, Unavailable for a
/// skill without a model, Interrupted when stop fired.
nlohmann::json serve_verify(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop = {});

}  // namespace lsp::planner
