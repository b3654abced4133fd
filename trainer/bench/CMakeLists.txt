# lsp-bench: the TT engine and skill-training benchmarks, one subcommand per *_bench.cpp, each
# registered with one line in main.cpp. The planner's benchmarks are lsp-plan-bench (planner/bench).
add_executable(lsp-bench main.cpp tt_bench.cpp skills_bench.cpp values_bench.cpp value_check.cpp lattice_dp.cpp table1/budgets.cpp table1/batch_jobs.cpp table1/job_common.cpp
                         table1/ttpi_job.cpp table1/report.cpp)
target_link_libraries(lsp-bench PRIVATE lsp_tt lsp_ttpi lsp_report CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)

# The batch runner (batch/): local worker processes, and MPI ranks when MPI is found (optional).
find_package(MPI COMPONENTS CXX QUIET)
add_library(lsp_batch STATIC batch/results_file.cpp batch/runner.cpp batch/local_pool.cpp)
target_include_directories(lsp_batch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_batch PUBLIC nlohmann_json::nlohmann_json PRIVATE lsp_report spdlog::spdlog)
if(MPI_CXX_FOUND)
  target_sources(lsp_batch PRIVATE batch/mpi_pool.cpp)
  target_link_libraries(lsp_batch PRIVATE MPI::MPI_CXX)
  message(STATUS "lsp-bench: MPI found, batches run under mpirun with one job per rank")
else()
  target_sources(lsp_batch PRIVATE batch/no_mpi.cpp)
  message(STATUS "lsp-bench: MPI not found, batches run local worker processes only")
endif()
target_link_libraries(lsp-bench PRIVATE lsp_batch)

# The build a results row was measured with, described at every build (not at configure time: rows
# measured after a commit must not name the one before).
set(lsp_bench_build_header ${CMAKE_CURRENT_BINARY_DIR}/generated/lsp_bench_build.hpp)
add_custom_target(lsp_bench_build_id
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${lsp_bench_build_header} -DFALLBACK=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_id.cmake
  BYPRODUCTS ${lsp_bench_build_header}
  COMMENT "lsp-bench: build id")
add_dependencies(lsp-bench lsp_bench_build_id)
target_include_directories(lsp-bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# SAC and PPO rows of Table I when lsp_rl (libtorch, optional) is built.
if(TARGET lsp_rl)
  target_sources(lsp-bench PRIVATE table1/rl_job.cpp)
  target_link_libraries(lsp-bench PRIVATE lsp_rl)
  target_compile_definitions(lsp-bench PRIVATE LSP_BENCH_HAS_RL=1)
else()
  target_sources(lsp-bench PRIVATE table1/no_rl_job.cpp)
endif()
