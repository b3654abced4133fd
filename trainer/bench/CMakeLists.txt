# lsp-bench: one program, one subcommand per benchmark; each subcommand lives in its own *_bench.cpp
# and registers itself with one line in main.cpp.
file(GLOB lsp_bench_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# The paper-table and daemon subcommands need more than lsp_tt: they are added below when their
# libraries exist.
list(FILTER lsp_bench_commands EXCLUDE REGEX "/(skills|optimizers|planners|daemon)_bench\\.cpp$")
add_executable(lsp-bench main.cpp ${lsp_bench_commands} bench_report.cpp)
target_link_libraries(lsp-bench PRIVATE lsp_tt CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)

# Table I: TTPI (lsp_ttpi), and SAC / PPO when lsp_rl (libtorch) is built.
if(TARGET lsp_ttpi)
  target_sources(lsp-bench PRIVATE skills_bench.cpp)
  target_link_libraries(lsp-bench PRIVATE lsp_ttpi)
  target_compile_definitions(lsp-bench PRIVATE LSP_BENCH_HAS_TTPI=1)
  if(TARGET lsp_rl)
    target_link_libraries(lsp-bench PRIVATE lsp_rl)
    target_compile_definitions(lsp-bench PRIVATE LSP_BENCH_HAS_RL=1)
  endif()
endif()

# Tables II, III and the daemon: planner/ is configured after trainer/, so its targets are tested
# when the build is generated.
set(lsp_bench_planner "$<AND:$<TARGET_EXISTS:lsp_planner>,$<TARGET_EXISTS:lsp_ttpi>>")
set(lsp_bench_daemon "$<AND:${lsp_bench_planner},$<TARGET_EXISTS:lsp_rpc>,$<TARGET_EXISTS:lsp-plannerd>>")
target_sources(lsp-bench PRIVATE
  $<${lsp_bench_planner}:${CMAKE_CURRENT_SOURCE_DIR}/bench_planning.cpp>
  $<${lsp_bench_planner}:${CMAKE_CURRENT_SOURCE_DIR}/optimizers_bench.cpp>
  $<${lsp_bench_planner}:${CMAKE_CURRENT_SOURCE_DIR}/planners_bench.cpp>
  $<${lsp_bench_daemon}:${CMAKE_CURRENT_SOURCE_DIR}/daemon_bench.cpp>)
target_link_libraries(lsp-bench PRIVATE $<TARGET_NAME_IF_EXISTS:lsp_planner> $<TARGET_NAME_IF_EXISTS:lsp_rpc>)
target_compile_definitions(lsp-bench PRIVATE
  LSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<${lsp_bench_planner}:LSP_BENCH_HAS_PLANNER=1>
  $<${lsp_bench_daemon}:LSP_BENCH_HAS_DAEMON=1>
  $<${lsp_bench_daemon}:LSP_PLANNERD_BINARY="$<TARGET_FILE:lsp-plannerd>">)
if(EXISTS ${PROJECT_SOURCE_DIR}/planner/daemon/CMakeLists.txt)
  add_dependencies(lsp-bench lsp-plannerd)
endif()
