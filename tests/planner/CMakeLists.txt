# Planner tests, one executable per part; each is added once its source and its library exist.
# To add a part: append it to the list and set planner_<part>_libs to the libraries it links.
set(planner_pddl_libs lsp_pddl)
set(planner_core_parts geometry optimizer mcts lsp request verification service bench folded symbolic_start)
foreach(part ${planner_core_parts})
  set(planner_${part}_libs lsp_planner)
endforeach()
set(planner_verification_libs lsp_planner lsp_policy)
set(planner_service_libs lsp_planner lsp_policy)

foreach(part pddl ${planner_core_parts})
  set(libs_ok TRUE)
  foreach(lib ${planner_${part}_libs})
    if(NOT TARGET ${lib})
      set(libs_ok FALSE)
    endif()
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${part}.cpp AND libs_ok)
    lsp_add_test(test_planner_${part} SOURCES test_${part}.cpp LIBS ${planner_${part}_libs})
    target_compile_definitions(test_planner_${part} PRIVATE
      LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
  endif()
endforeach()
