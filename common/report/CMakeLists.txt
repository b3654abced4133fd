# What benchmark programs write (markdown tables, CSV files, mean ± std, SVG bar and line charts;
# standard library only) and the front every benchmark program shares (bench_program.hpp: CLI11, spdlog).
add_library(lsp_report bench_report.cpp line_chart.cpp)
target_include_directories(lsp_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_report PUBLIC CLI11::CLI11 spdlog::spdlog)
