#include "planner/daemon/planner_methods.hpp"

#include "planner/rpc/params.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "planner/core/service.hpp"
#include "planner/execution/execute_request.hpp"

namespace lsp::planner {

namespace {

std::shared_ptr<const PlannerState> current(const Snapshot<PlannerState>& state) {
  auto s = state.get();
  if (!s) throw RpcError(rpc_code::not_ready, "no state loaded yet");
  return s;
}

// The reply for a list of loaded things, optionally filtered to one `name`.
template <class Items>
nlohmann::json listing(const PlannerState& s, const Items& items, const nlohmann::json& params, const char* key,
                       const char* what) {
  const std::string name = optional_param<std::string>(params, "name", "");
  nlohmann::json out = nlohmann::json::array();
  for (const auto& item : items)
    if (name.empty() || item.name == name) out.push_back(item.summary);
  if (!name.empty() && out.empty()) {
    std::string loaded;
    for (const auto& item : items) loaded += (loaded.empty() ? "" : ", ") + item.name;
    throw InvalidParams("name", std::string("no ") + what + " '" + name + "' is loaded; loaded: " +
                                    (loaded.empty() ? std::string("none") : loaded));
  }
  return {{"generation", s.generation}, {key, std::move(out)}, {"skipped", s.skipped}};
}

}  // namespace

void add_planner_methods(Dispatcher& dispatcher, const Snapshot<PlannerState>& state) {
  dispatcher.add("skills", [&state](const nlohmann::json& params, const RequestContext&) {
    const auto s = current(state);
    return listing(*s, s->skills, params, "skills", "skill");
  });
  dispatcher.add("domains", [&state](const nlohmann::json& params, const RequestContext&) {
    const auto s = current(state);
    return listing(*s, s->domains, params, "domains", "domain");
  });
  // plan / verify read `current(state)` once per request so that a reload during the request does not
  // change the models under it. The planner's RequestError names the field: it becomes invalid_params;
  // Unavailable (a skill without a model) is the daemon's state: not_ready.
  // plan and verify: at most a minute each, whatever the request asks.
  constexpr MethodLimits planning_limits{60000};
  auto service = [](const PlannerState& s) -> const PlanService& {
    if (!s.plan_service) throw RpcError(rpc_code::not_ready, "the plan service is not loaded");
    return *s.plan_service;
  };
  auto guarded = [](const RequestContext& ctx, auto&& body) -> nlohmann::json {
    try {
      return body();
    } catch (const RequestError& e) {
      const std::string what = e.what();
      const std::string prefix = e.field() + ": ";
      throw InvalidParams(e.field(), what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size()) : what);
    } catch (const Unavailable& e) {
      throw RpcError(rpc_code::not_ready, e.what());
    } catch (const Interrupted&) {
      ctx.check();  // the deadline or a cancellation stopped it: say which
      throw RpcError(rpc_code::cancelled, "request cancelled");
    }
  };
  dispatcher.add(
      "plan",
      [&state, service, guarded](const nlohmann::json& params, const RequestContext& ctx) {
        const auto s = current(state);
        // Anytime results: each progress report goes to the client as a plan.progress notification
        // naming this request's id, ahead of the reply.
        const auto progress = [&ctx](const nlohmann::json& report) {
          nlohmann::json p{{"id", ctx.id}};
          p.update(report);
          ctx.notify("plan.progress", p);
        };
        return guarded(ctx, [&] { return serve_plan(service(*s), params, ctx.stop_callback(), ctx.remaining_ms(), progress); });
      },
      planning_limits);
  dispatcher.add(
      "verify",
      [&state, service, guarded](const nlohmann::json& params, const RequestContext& ctx) {
        const auto s = current(state);
        return guarded(ctx, [&] { return serve_verify(service(*s), params, ctx.stop_callback()); });
      },
      planning_limits);
  // execute: plans, then runs the plan in MuJoCo, at most ten minutes; the deadline and a disconnect
  // stop planning and execution alike, and a stopped execution answers with the deadline or
  // cancellation error rather than a partial result.
  constexpr MethodLimits execution_limits{600000};
  dispatcher.add(
      "execute",
      [&state, service, guarded](const nlohmann::json& params, const RequestContext& ctx) {
        const auto s = current(state);
        return guarded(ctx, [&] {
          nlohmann::json out = serve_execute(service(*s), params, ctx.stop_callback(), ctx.remaining_ms());
          ctx.check();
          return out;
        });
      },
      execution_limits);
  dispatcher.add("scene", [&state, service, guarded](const nlohmann::json& params, const RequestContext& ctx) {
    const auto s = current(state);
    return guarded(ctx, [&] { return serve_scene(service(*s), params); });
  });
}

}  // namespace lsp::planner
