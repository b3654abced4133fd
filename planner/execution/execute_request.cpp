#include "planner/execution/execute_request.hpp"

#include <cmath>
#include <set>

#include "common/base/text.hpp"
#include "common/sim/scene.hpp"
#include "planner/core/request.hpp"
#include "planner/execution/scene_from_geometry.hpp"

namespace lsp::planner {
namespace {


nlohmann::json pose_json(const Eigen::VectorXd& p) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < p.size(); ++i) a.push_back(p(i));
  return a;
}

}  // namespace

nlohmann::json serve_scene(const PlanService& service, const nlohmann::json& params) {
  if (!params.is_object()) throw RequestError("params", "expected a JSON object");
  for (const auto& [k, v] : params.items())
    if (k != "domain") throw RequestError(k, "unknown field; allowed: domain");
  if (!params.contains("domain") || !params["domain"].is_string()) throw RequestError("domain", "missing or not a string");
  const std::string name = params["domain"].get<std::string>();
  const auto it = service.domains.find(name);
  if (it == service.domains.end()) {
    std::string known;
    for (const auto& [k, d] : service.domains) known += (known.empty() ? "" : ", ") + k;
    throw RequestError("domain", "unknown domain '" + name + "'; loaded: " + (known.empty() ? std::string("none") : known));
  }
  try {
    return {{"domain", name}, {"mjcf", sim::mjcf(scene_spec(it->second.geometry))}};
  } catch (const std::invalid_argument& e) {
    throw RequestError("domain", e.what());
  }
}

nlohmann::json execution_to_json(const ExecutionResult& r, const DomainGeometry& g, bool samples) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : r.steps)
    steps.push_back({{"action", s.action}, {"skill", s.skill}, {"success", s.success}, {"residual", s.residual},
                     {"duration_s", s.duration_s}, {"off_plan", s.off_plan}, {"plan", s.plan}});
  nlohmann::json replans = nlohmann::json::array();
  for (const auto& p : r.replans) replans.push_back({{"after_step", p.after_step}, {"off_plan", p.off_plan}, {"actions", p.actions}});
  nlohmann::json out = {{"steps", steps},         {"replans", replans},   {"final_error", r.final_error},
                        {"success", r.success},   {"failure", r.failure}, {"sim_s", r.sim_s},
                        {"wall_ms", r.wall_ms},   {"final", configuration_to_json(r.final_configuration, g)}};
  const Scene& sc = g.scene;
  out["scene"] = {{"table_x", {sc.table_x_lo, sc.has_edge ? std::min(sc.table_x_hi, sc.edge_x) : sc.table_x_hi}},
                  {"table_y", {sc.table_y_lo, sc.table_y_hi}},
                  {"table_z", sc.table_z},
                  {"wall_y", sc.has_wall ? nlohmann::json(sc.wall_y) : nlohmann::json(nullptr)},
                  {"object_size", {sc.object_size(0), sc.object_size(1), sc.object_size(2)}},
                  {"hook", g.has_tool ? nlohmann::json({{"handle", sc.hook_handle}, {"bar", sc.hook_bar}, {"thickness", sc.hook_thickness}})
                                      : nlohmann::json(nullptr)}};
  if (samples) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : r.samples)
      a.push_back({{"t", s.t}, {"step", s.step}, {"skill", s.skill}, {"object", pose_json(s.object)}, {"hand", pose_json(s.hand)},
                   {"tool", pose_json(s.tool)}, {"disturbed", s.disturbed}});
    out["samples"] = a;
  }
  return out;
}

nlohmann::json serve_execute(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop,
                             double remaining_ms) {
  if (!params.is_object()) throw RequestError("params", "expected a JSON object");
  static const std::set<std::string> own{"solution", "friction_scale", "mass_scale",  "observation_noise", "disturbance",
                                         "perturbation_seed", "replan", "horizon_s", "samples"};
  nlohmann::json plan_part = nlohmann::json::object();
  for (const auto& [k, v] : params.items())
    if (!own.count(k)) plan_part[k] = v;
  if (plan_part.contains("verify")) throw RequestError("verify", "not an execute field (execution replaces verification)");
  ParsedRequest r = parse_plan_request(plan_part, service.domains);
  const PlanningDomain& domain = *r.domain;
  for (const auto& s : required_skills(domain.geometry))
    if (!service.models.count(s)) throw Unavailable("no trained policy loaded for skill '" + s + "' (domain " + domain.name + ")");

  ExecuteConfig ec;
  sim::Perturbation& p = ec.perturbation;
  if (params.contains("friction_scale")) p.friction_scale = request_number(params["friction_scale"], "friction_scale", 0, 10, true);
  if (params.contains("mass_scale")) p.mass_scale = request_number(params["mass_scale"], "mass_scale", 0, 10, true);
  if (params.contains("observation_noise")) p.observation_noise = request_number(params["observation_noise"], "observation_noise", 0, 0.1);
  if (params.contains("perturbation_seed"))
    p.seed = static_cast<std::uint64_t>(request_number(params["perturbation_seed"], "perturbation_seed", 0, 9.0e15));
  if (params.contains("disturbance")) {
    const auto& q = params["disturbance"];
    if (!q.is_object()) throw RequestError("disturbance", "expected {force: [fx, fy, fz], start_s, duration_s}");
    for (const auto& [k, v] : q.items())
      if (k != "force" && k != "start_s" && k != "duration_s") throw RequestError("disturbance." + k, "unknown field; allowed: force, start_s, duration_s");
    if (!q.contains("force") || !q["force"].is_array() || q["force"].size() != 3)
      throw RequestError("disturbance.force", "expected an array of 3 numbers (N)");
    for (int i = 0; i < 3; ++i) p.push_force_n(i) = request_number(q["force"][i], "disturbance.force[" + std::to_string(i) + "]", -100, 100);
    if (p.push_force_n.norm() > 100) throw RequestError("disturbance.force", "|f| = " + std::to_string(p.push_force_n.norm()) + " N is above 100 N");
    p.push_start_s = q.contains("start_s") ? request_number(q["start_s"], "disturbance.start_s", 0, 1e4) : 0.0;
    p.push_duration_s = q.contains("duration_s") ? request_number(q["duration_s"], "disturbance.duration_s", 0, 60) : 0.5;
  }
  if (params.contains("replan")) ec.max_replans = static_cast<int>(request_number(params["replan"], "replan", 0, 20));
  if (params.contains("horizon_s")) ec.horizon_s = request_number(params["horizon_s"], "horizon_s", 0, 600, true);
  bool samples = true;
  if (params.contains("samples")) {
    if (!params["samples"].is_boolean()) throw RequestError("samples", "expected true or false");
    samples = params["samples"].get<bool>();
  }
  int which = 1;
  if (params.contains("solution")) which = static_cast<int>(request_number(params["solution"], "solution", 1, 100));

  if (remaining_ms > 0) r.query.deadline_ms = r.query.deadline_ms ? std::min(*r.query.deadline_ms, remaining_ms) : remaining_ms;
  PlannerConfig pc;
  pc.stop = stop;
  const PlanResult planned = plan(domain, service.library, r.query, pc);
  if (static_cast<int>(planned.solutions.size()) < which)
    throw RequestError("solution", std::to_string(which) + " is beyond the " + std::to_string(planned.solutions.size()) +
                                       " solution(s) found (planner status " + planned.stats.status + ")");
  ec.stop = stop;
  ec.planner = pc;
  PlanQuery q = r.query;
  q.deadline_ms.reset();
  const Solution& sol = planned.solutions[which - 1];
  const ExecutionResult ex = execute_plan(domain, service.library, service.models, q, sol, ec);
  nlohmann::json out = execution_to_json(ex, domain.geometry, samples);
  out["plan"] = solution_to_json(sol, domain.geometry);
  out["target"] = configuration_to_json(r.query.target.value, domain.geometry);
  out["target_scored"] = r.query.target.scored;
  if (p.push_start_s >= 0 && p.push_force_n.norm() > 0)
    out["disturbance"] = {{"force", {p.push_force_n(0), p.push_force_n(1), p.push_force_n(2)}}, {"start_s", p.push_start_s}, {"duration_s", p.push_duration_s}};
  return out;
}

}  // namespace lsp::planner
