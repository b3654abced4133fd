# lsp_sim: MuJoCo scenes generated from the domain data, the simulated world with its floating hand,
# and the closed-loop execution of stored skill policies in it.
find_package(mujoco REQUIRED)
# Debian 12's mujoco config lists /usr/include/libqhull_r/, which only libqhull-dev provides and which
# MuJoCo's public headers do not need: keep the include directories that exist.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing "")
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
add_library(lsp_sim physics.cpp scene.cpp domain_scene.cpp world.cpp skill_execution.cpp executor.cpp support_guard.cpp skill_trial.cpp)
target_include_directories(lsp_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_sim PUBLIC lsp_skills lsp_policy lsp_domain lsp_base mujoco::mujoco nlohmann_json::nlohmann_json spdlog::spdlog Eigen3::Eigen)
