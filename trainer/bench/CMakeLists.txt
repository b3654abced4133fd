# lsp-bench: one program, one subcommand per benchmark; each subcommand lives in its own *_bench.cpp
# and registers itself with one line in main.cpp.
file(GLOB lsp_bench_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# The paper-table and daemon subcommands need more than lsp_tt: they are added below when their
# libraries exist.
list(FILTER lsp_bench_commands EXCLUDE REGEX "/(skills|optimizers|planners|daemon)_bench\\.cpp$")
# Tables, CSV and SVG writers of every subcommand.
add_library(lsp_bench_report STATIC bench_report.cpp line_chart.cpp)
target_include_directories(lsp_bench_report PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(lsp-bench main.cpp ${lsp_bench_commands})
target_link_libraries(lsp-bench PRIVATE lsp_bench_report lsp_tt CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)

# The batch runner (batch/): local worker processes, and MPI ranks when MPI is found (optional).
find_package(MPI COMPONENTS CXX QUIET)
add_library(lsp_batch STATIC batch/results_file.cpp batch/runner.cpp batch/local_pool.cpp)
target_include_directories(lsp_batch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_batch PUBLIC nlohmann_json::nlohmann_json PRIVATE lsp_bench_report spdlog::spdlog)
if(MPI_CXX_FOUND)
  target_sources(lsp_batch PRIVATE batch/mpi_pool.cpp)
  target_link_libraries(lsp_batch PRIVATE MPI::MPI_CXX)
  message(STATUS "lsp-bench: MPI found, batches run under mpirun with one job per rank")
else()
  target_sources(lsp_batch PRIVATE batch/no_mpi.cpp)
  message(STATUS "lsp-bench: MPI not found, batches run local worker processes only")
endif()
target_link_libraries(lsp-bench PRIVATE lsp_batch)

# The build a results row was measured with.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE lsp_bench_build
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT lsp_bench_build)
  set(lsp_bench_build "${PROJECT_VERSION}")
endif()

# Table I: TTPI (lsp_ttpi), and SAC / PPO when lsp_rl (libtorch) is built.
if(TARGET lsp_ttpi)
  target_sources(lsp-bench PRIVATE skills_bench.cpp table1/budgets.cpp table1/batch_jobs.cpp table1/job_common.cpp table1/ttpi_job.cpp
                                    table1/report.cpp)
  target_link_libraries(lsp-bench PRIVATE lsp_ttpi)
  target_compile_definitions(lsp-bench PRIVATE LSP_BENCH_HAS_TTPI=1)
  set_source_files_properties(table1/job_common.cpp table1/batch_jobs.cpp PROPERTIES COMPILE_DEFINITIONS "LSP_BENCH_BUILD=\"${lsp_bench_build}\"")
  if(TARGET lsp_rl)
    target_sources(lsp-bench PRIVATE table1/rl_job.cpp)
    target_link_libraries(lsp-bench PRIVATE lsp_rl)
    target_compile_definitions(lsp-bench PRIVATE LSP_BENCH_HAS_RL=1)
  else()
    target_sources(lsp-bench PRIVATE table1/no_rl_job.cpp)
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
