# lsp-bench: one program, one subcommand per benchmark; each subcommand lives in its own *_bench.cpp
# and registers itself with one line in main.cpp.
file(GLOB lsp_bench_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(lsp-bench main.cpp ${lsp_bench_commands})
target_link_libraries(lsp-bench PRIVATE lsp_tt CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)
