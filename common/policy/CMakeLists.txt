# The TT policy (advantage model -> action), batched rollouts of a policy in a skill simulator, and the
# stored skill model (skill + value + policy rebuilt from the store). Shared by the trainer (TTPI,
# metrics) and the planner (plan verification).
add_library(lsp_policy tt_policy.cpp rollout.cpp skill_model.cpp)
target_include_directories(lsp_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_policy PUBLIC lsp_tt lsp_skills lsp_store nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
