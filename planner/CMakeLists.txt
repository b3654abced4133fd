# planner/: PDDL, long-horizon geometry, optimisers, MCTS, LSP and STAP loops, daemon and client.
foreach(dir pddl core execution daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
