#pragma once
// The `execute` method: plan (the plan request's fields), then execute one solution in MuJoCo with the
// requested perturbations and replanning. Own fields (all optional):
//   solution [1, solutions] = 1; friction_scale (0, 10] = 1; mass_scale (0, 10] = 1;
//   observation_noise [0, 0.1] (m and rad) = 0; push {force: [fx, fy, fz] N (|f| <= 100),
//   start_s >= 0, duration_s [0, 60]}; perturbation_seed >= 0 = 0; replan [0, 20] = 0 (replans
//   allowed); horizon_s (0, 600] = 20 (longest skill segment); samples (bool) = true.
// Result: {plan: <solution>, steps: [{action, skill, success, residual, duration_s, off_plan, plan}],
//   replans: [{after_step, off_plan, actions}], final_error, success, failure, sim_s, wall_ms,
//   final: <configuration>, target, push, samples: [{t, step, skill, object[6], hand[6], tool[3],
//   disturbed}] (every 0.05 s of simulated time)}.

#include <functional>

#include <nlohmann/json.hpp>

#include "planner/core/service.hpp"
#include "planner/execution/plan_execution.hpp"

namespace lsp::planner {

/// Throws RequestError naming the field for bad input (unknown domain, NaN or negative scales, a push
/// force of 1e9 N, steps out of limits, ...). `stop` is polled while planning and executing; when it
/// ends the execution the result says failure "stopped" (the caller decides what that means).
nlohmann::json serve_execute(const PlanService& service, const nlohmann::json& params, const std::function<bool()>& stop = {},
                             double remaining_ms = 0.0);

/// The `scene` method: {domain} -> {domain, mjcf}: the MuJoCo model of the domain's scene (open it in
/// MuJoCo's viewer: `simulate scene.xml`). Throws RequestError naming the field.
nlohmann::json serve_scene(const PlanService& service, const nlohmann::json& params);

/// The execution result as JSON (the `execute` result without "plan").
nlohmann::json execution_to_json(const ExecutionResult& r, const DomainGeometry& g, bool samples = true);

}  // namespace lsp::planner
