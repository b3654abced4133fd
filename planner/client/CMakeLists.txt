# lsp-plan: the client of lsp-plannerd. Flags -> request, human text and SVG of results, the
# subcommands. Speaks JSON to the daemon: links only lsp_rpc's client side and the load generator,
# never the planner core, HDF5 or OpenMP.
add_library(lsp_plan_client plan_args.cpp plan_explanation.cpp plan_format.cpp plan_svg.cpp execute_svg.cpp plan_client.cpp)
target_include_directories(lsp_plan_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_plan_client PUBLIC lsp_base lsp_domain lsp_rpc lsp_load nlohmann_json::nlohmann_json)

add_executable(lsp-plan lsp_plan_main.cpp)
target_link_libraries(lsp-plan PRIVATE lsp_plan_client CLI11::CLI11)
