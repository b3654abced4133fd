# lsp_execution: plans executed in MuJoCo (the domain's scene, each step's skill closed-loop, replanning)
# and the `execute` request. Uses the planner core and common/sim.
add_library(lsp_execution scene_from_geometry.cpp plan_execution.cpp execute_request.cpp)
target_include_directories(lsp_execution PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_execution PUBLIC lsp_planner lsp_sim lsp_policy nlohmann_json::nlohmann_json spdlog::spdlog)
