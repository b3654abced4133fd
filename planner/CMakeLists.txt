# planner/: PDDL, long-horizon geometry, optimisers, MCTS, LSP and STAP loops (core), plan
# execution in MuJoCo (execution), the generic
# JSON-RPC layer (rpc), the daemon lsp-plannerd (daemon), the client lsp-plan (client) and the
# planning benchmarks lsp-plan-bench (bench).
add_subdirectory(pddl)
add_subdirectory(core)
add_subdirectory(execution)
add_subdirectory(rpc)
add_subdirectory(daemon)
add_subdirectory(client)
add_subdirectory(bench)
