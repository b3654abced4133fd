# lsp_load: N concurrent JSON-RPC clients -> throughput, latency percentiles, failures (used by
# `lsp-plan-bench daemon` and `lsp-plan load`).
add_library(lsp_load load_generator.cpp)
target_include_directories(lsp_load PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_load PUBLIC lsp_rpc nlohmann_json::nlohmann_json)

# lsp_bench_data: a domain's benchmarks.json (the optimiser benchmark's skeleton, the random targets),
# read by the benchmarks and the planner tests.
add_library(lsp_bench_data benchmark_data.cpp)
target_include_directories(lsp_bench_data PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_bench_data PUBLIC lsp_planner lsp_base nlohmann_json::nlohmann_json)

# lsp-plan-bench: the planning benchmarks, one subcommand per *_bench.cpp, each registered with one
# line in main.cpp. A store that lacks a skill is completed by running lsp-train (the planner never
# links the trainer).
add_executable(lsp-plan-bench main.cpp bench_planning.cpp optimizers_bench.cpp planners_bench.cpp daemon_bench.cpp execute_bench.cpp)
target_link_libraries(lsp-plan-bench PRIVATE lsp_planner lsp_bench_data lsp_execution lsp_load lsp_report CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)
target_compile_definitions(lsp-plan-bench PRIVATE
  LSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LSP_PLANNERD_BINARY="$<TARGET_FILE:lsp-plannerd>"
  LSP_TRAIN_BINARY="$<TARGET_FILE:lsp-train>")
add_dependencies(lsp-plan-bench lsp-plannerd lsp-train)
