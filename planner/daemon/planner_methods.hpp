#pragma once
// The planner's JSON-RPC methods: thin handlers that read the current PlannerState snapshot.
// `skills` and `domains` are here; `plan` and `verify` go next to them once the planner core exists.

#include "planner/rpc/dispatcher.hpp"
#include "planner/daemon/planner_state.hpp"
#include "planner/rpc/snapshot.hpp"

namespace lsp::planner {

/// Registers `skills` and `domains`. `state` must outlive the dispatcher's use.
///  - skills  {name?: string}: {"generation", "skills": [summary...], "skipped": [...]}; with `name`, only
///    that skill (invalid_params naming `name` if it is not loaded).
///  - domains {name?: string}: the same for domains.
void add_planner_methods(Dispatcher& dispatcher, const Snapshot<PlannerState>& state);

}  // namespace lsp::planner
