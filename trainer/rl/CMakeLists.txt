# SAC and PPO baselines (libtorch C++ frontend) on the skill MDPs, for Table I. Optional: built only
# when LSP_WITH_TORCH is on and libtorch is found; torch headers stay inside the .cpp files (pimpl).
if(NOT LSP_WITH_TORCH)
  message(STATUS "lsp_rl: LSP_WITH_TORCH is off, SAC/PPO baselines not built")
  return()
endif()
find_package(Torch CONFIG QUIET PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
if(NOT Torch_FOUND)
  message(STATUS "lsp_rl: libtorch not found (scripts/install-deps.sh --with-torch), SAC/PPO baselines not built")
  return()
endif()
add_library(lsp_rl continuous_actions.cpp rl_agent.cpp checkpointer.cpp sac.cpp ppo.cpp)
target_include_directories(lsp_rl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_rl PUBLIC lsp_ttpi lsp_policy lsp_skills lsp_tt PRIVATE ${TORCH_LIBRARIES} spdlog::spdlog)

add_executable(lsp-rl main.cpp)
target_link_libraries(lsp-rl PRIVATE lsp_rl lsp_ttpi CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
