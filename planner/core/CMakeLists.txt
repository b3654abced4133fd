# lsp_planner: long-horizon geometry, the subgoal objective, optimisers (CEM-MD, shooting, TTGO), MCTS,
# the LSP and STAP loops, plan verification, and the request/result JSON.
foreach(lib lsp_pddl lsp_skills lsp_store lsp_tt)
  if(NOT TARGET ${lib})
    message(STATUS "lsp_planner: skipped until ${lib} exists")
    return()
  endif()
endforeach()
set(lsp_planner_sources geometry.cpp objective.cpp optimizer.cpp)
foreach(src mcts.cpp planner.cpp request.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND lsp_planner_sources ${src})
  endif()
endforeach()
add_library(lsp_planner ${lsp_planner_sources})
target_include_directories(lsp_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_planner PUBLIC lsp_pddl lsp_skills lsp_store lsp_tt nlohmann_json::nlohmann_json spdlog::spdlog
                      OpenMP::OpenMP_CXX)
# Verification rolls out the stored TT policies: it needs common/policy.
if(TARGET lsp_policy AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/verification.cpp)
  target_sources(lsp_planner PRIVATE verification.cpp)
  target_link_libraries(lsp_planner PUBLIC lsp_policy)
  target_compile_definitions(lsp_planner PUBLIC LSP_PLANNER_HAS_POLICY=1)
endif()
