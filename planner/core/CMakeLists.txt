# lsp_planner: long-horizon geometry, the subgoal objective, optimisers (CEM-MD, shooting, TTGO), the
# skeleton searches (MCTS, breadth first) behind one interface and their registry, the planning loop,
# plan verification (rolls out the stored TT policies), the plan/verify service, the symbolic start derived
# from the poses, explanations, and the request/result JSON.
# One operator model per geometry.json kind, each in its own file under operators/.
file(GLOB lsp_operator_models CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/operators/*.cpp)
add_library(lsp_planner breadth_first.cpp explanation.cpp folded_tt.cpp geometry.cpp objective.cpp optimizer.cpp mcts.cpp planner.cpp
            request.cpp search.cpp search_registry.cpp symbolic_start.cpp value_rounding.cpp verification.cpp service.cpp ${lsp_operator_models})
target_include_directories(lsp_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_planner PUBLIC lsp_domain lsp_pddl lsp_skills lsp_store lsp_tt lsp_policy nlohmann_json::nlohmann_json
                      spdlog::spdlog OpenMP::OpenMP_CXX)
