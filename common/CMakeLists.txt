# common/: the floor both the trainer and the planner stand on. Never depends on them.
foreach(dir tt store skills)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
