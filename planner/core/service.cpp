#include "planner/core/service.hpp"

#include <cmath>
#include <set>

#include "common/base/text.hpp"
#include "common/store/value_units.hpp"
#include "planner/core/optimizer.hpp"
#include "planner/core/explanation.hpp"
#include "planner/core/verification.hpp"

namespace lsp::planner {
namespace {

std::vector<std::string> missing_of(const DomainGeometry& g, const SkillLibrary& lib) {
  std::vector<std::string> m;
  for (const auto& s : required_skills(g))
    if (!lib.count(s)) m.push_back(s);
  return m;
}

// Throws Unavailable when a skill of the domain has no model: the daemon's store, not the request.
void require_skills(const DomainGeometry& g, const SkillLibrary& lib) {
  const std::vector<std::string> missing = missing_of(g, lib);
  if (missing.empty()) return;
  std::string names;
  for (const auto& s : missing) names += (names.empty() ? "" : ", ") + s;
  throw Unavailable("domain '" + g.domain + "' cannot be planned in: the loaded store has no model for skill(s) " + names +
                    " (train them into the store, then reload)");
}

ExecutorMap executors(const PlanService& s) { return executors_from(s.models); }

bool can_verify(const PlanService& s, const std::vector<std::string>& skills) {
  for (const auto& k : skills)
    if (!s.models.count(k)) return false;
  return true;
}

nlohmann::json verification_json(const Verification& v) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : v.steps) steps.push_back({{"action", s.action}, {"skill", s.skill}, {"success", s.success}, {"residual", s.residual}});
  return {{"steps", steps}, {"final_error", v.final_error}, {"verified", v.verified}};
}

nlohmann::json z_json(const Eigen::VectorXd& z) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index j = 0; j < z.size(); ++j) a.push_back(z(j));
  return a;
}

// A solution as the result lists it, with its decision vector for `verify`.
nlohmann::json solution_json(const Solution& s, const DomainGeometry& g) {
  nlohmann::json j = solution_to_json(s, g);
  j["z"] = z_json(s.z);
  return j;
}


}  // namespace

std::vector<std::string> missing_skills(const PlanService& service, const std::string& domain) {
  const auto it = service.domains.find(domain);
  if (it == service.domains.end()) return {};
  return missing_of(it->second.geometry, service.library);
}

void check_optimizer_options(const nlohmann::json& options) {
  if (!options.is_object()) throw std::invalid_argument("optimizer options: expected a JSON object {optimizer: {field: value}}, got " + options.dump());
  for (const auto& [name, overrides] : options.items()) make_optimizer(name, overrides);
}

std::shared_ptr<const PlanService> make_plan_service(const std::vector<store::Model>& models,
                                                     const std::vector<std::filesystem::path>& domain_dirs, double value_round,
                                                     const nlohmann::json& optimizer_options) {
  check_optimizer_options(optimizer_options);
  auto s = std::make_shared<PlanService>();
  s->optimizer_options = optimizer_options;
  for (const auto& m : models) {
    try {
      store::require_reward_values(m);
    } catch (const std::exception& e) {
      s->skipped.push_back(std::string("skill '") + m.skill + "': " + e.what());
      continue;
    }
    try {
      store::Model planning = m;
      s->value_rounding[m.skill] = round_value(planning, value_round);
      s->library[m.skill] = std::move(planning);
    } catch (const std::exception& e) {
      s->skipped.push_back(std::string("skill '") + m.skill + "': " + e.what());
      continue;
    }
    try {
      s->models.emplace(m.skill, policy::skill_model_from(m));
    } catch (const std::exception& e) {
      s->skipped.push_back("policy of skill '" + m.skill + "' (verification unavailable): " + e.what());
    }
  }
  for (const auto& dir : domain_dirs) {
    if (!std::filesystem::is_regular_file(dir / "geometry.json") || !std::filesystem::is_regular_file(dir / "problem.pddl")) {
      s->skipped.push_back("domain '" + dir.filename().string() + "': no geometry.json or problem.pddl, cannot plan in it");
      continue;
    }
    try {
      PlanningDomain d = load_planning_domain(dir);
      const std::string name = dir.filename().string();
      s->domains.emplace(name, std::move(d));
    } catch (const std::exception& e) {
      s->skipped.push_back("domain '" + dir.filename().string() + "': " + e.what());
    }
  }
  return s;
}

nlohmann::json serve_plan(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop,
                          double remaining_ms, const std::function<void(const nlohmann::json&)>& progress) {
  ParsedRequest r = parse_plan_request(params, service.domains);
  require_skills(r.domain->geometry, service.library);
  if (remaining_ms > 0) r.query.deadline_ms = r.query.deadline_ms ? std::min(*r.query.deadline_ms, remaining_ms) : remaining_ms;
  PlannerConfig config;
  config.stop = stop;
  if (service.optimizer_options.contains(r.query.optimizer)) config.optimizer_options = service.optimizer_options[r.query.optimizer];
  const DomainGeometry& geometry = r.domain->geometry;
  if (r.progress && progress)
    config.on_progress = [&](ProgressEvent event, const Solution& s, double elapsed_ms) {
      progress({{"event", event == ProgressEvent::solution ? "solution" : "improved"},
                {"elapsed_ms", elapsed_ms},
                {"solution", solution_json(s, geometry)}});
    };
  PlanResult res = plan(*r.domain, service.library, r.query, config);
  if (r.verify) {
    const ExecutorMap ex = executors(service);
    for (auto& s : res.solutions)
      if (can_verify(service, s.evaluation.skills)) s.verified = verify_solution(r.domain->geometry, s, ex).verified;
  }
  nlohmann::json out = result_to_json(res, r.domain->geometry);
  out["symbolic_init"] = symbolic_start_json(r);
  if (r.explain || res.solutions.empty()) {
    const double threshold = config.error_threshold > 0 ? config.error_threshold : r.domain->geometry.success_error;
    out["explanation"] = explain_plan(*r.domain, service.library, r.query, res, threshold, config.violation_tolerance);
  }
  for (std::size_t i = 0; i < res.solutions.size(); ++i) out["solutions"][i]["z"] = z_json(res.solutions[i].z);
  return out;
}

nlohmann::json serve_verify(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop) {
  if (!params.is_object()) throw RequestError("params", "expected a JSON object");
  static const std::set<std::string> own{"actions", "z", "steps", "observation_noise", "disturbance_step", "disturbance_m", "seed"};
  nlohmann::json plan_part = nlohmann::json::object();
  for (const auto& [k, v] : params.items()) {
    if (own.count(k)) continue;
    if (k != "domain" && k != "initial" && k != "target")
      throw RequestError(k, "unknown field; allowed: domain, initial, target, actions, z, steps, observation_noise, disturbance_step, "
                            "disturbance_m, seed");
    plan_part[k] = v;
  }
  const ParsedRequest r = parse_plan_request(plan_part, service.domains);
  const DomainGeometry& g = r.domain->geometry;
  if (!params.contains("actions") || !params["actions"].is_array() || params["actions"].empty())
    throw RequestError("actions", "missing or not a non-empty array of operator names");
  std::vector<std::string> actions;
  for (std::size_t i = 0; i < params["actions"].size(); ++i) {
    const auto& a = params["actions"][i];
    const std::string f = "actions[" + std::to_string(i) + "]";
    if (!a.is_string()) throw RequestError(f, "expected an operator name");
    if (!g.operators.count(a.get<std::string>())) throw RequestError(f, "unknown operator '" + a.get<std::string>() + "' in domain " + g.domain);
    actions.push_back(a.get<std::string>());
  }
  require_skills(g, service.library);
  SkeletonObjective obj(g, service.library, actions, r.query.initial, r.query.target);
  if (!params.contains("z") || !params["z"].is_array() || static_cast<int>(params["z"].size()) != obj.num_variables())
    throw RequestError("z", "expected an array of " + std::to_string(obj.num_variables()) + " numbers (the plan's decision vector)");
  Eigen::VectorXd z(obj.num_variables());
  for (int j = 0; j < obj.num_variables(); ++j) z(j) = request_number(params["z"][j], "z[" + std::to_string(j) + "]", -1e6, 1e6);
  Solution s;
  s.actions = actions;
  s.skeleton = actions;
  s.z = z;
  s.evaluation = obj.details(z);
  for (const auto& k : s.evaluation.skills)
    if (!service.models.count(k)) throw Unavailable("no trained policy loaded for skill '" + k + "' (its model cannot be rolled out)");
  VerifyConfig vc;
  vc.stop = stop;
  if (params.contains("steps")) vc.steps = static_cast<int>(request_number(params["steps"], "steps", 1, max_verify_steps));
  if (params.contains("observation_noise")) vc.observation_noise = request_number(params["observation_noise"], "observation_noise", 0, 1);
  if (params.contains("disturbance_step")) vc.disturbance_step = static_cast<int>(request_number(params["disturbance_step"], "disturbance_step", -1, 1e7));
  if (params.contains("disturbance_m")) vc.disturbance_m = request_number(params["disturbance_m"], "disturbance_m", -1, 1);
  if (params.contains("seed")) vc.seed = static_cast<std::uint64_t>(request_number(params["seed"], "seed", 0, 9.0e15));
  const Verification v = verify_solution(g, s, executors(service), vc);
  if (v.interrupted) throw Interrupted("verify: stopped before the rollouts were done");
  nlohmann::json out = verification_json(v);
  out["planned_final_error"] = s.evaluation.final_error;
  return out;
}

}  // namespace lsp::planner
