# common/: the floor both the trainer and the planner stand on. Never depends on them.
# Order matters: a library is added after the ones it links to.
foreach(dir tt store skills policy sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
