# What benchmark programs write: markdown tables, CSV files, mean ± std, SVG bar and line charts. Standard
# library only, so every benchmark program can link it.
add_library(lsp_report bench_report.cpp line_chart.cpp)
target_include_directories(lsp_report PUBLIC ${PROJECT_SOURCE_DIR})
