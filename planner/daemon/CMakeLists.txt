# The daemon: lsp_rpc (generic JSON-RPC over a Unix socket: framing, dispatch, errors, server, client),
# lsp_planner_service (the planner's state and methods), lsp-plannerd and lsp-plan.
add_library(lsp_rpc
  dispatcher.cpp
  load_generator.cpp
  line_framer.cpp
  request_stats.cpp
  rpc_client.cpp
  rpc_error.cpp
  rpc_server.cpp
  signal_pipe.cpp
  unix_socket.cpp
  worker_pool.cpp)
target_include_directories(lsp_rpc PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(lsp_rpc PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)

# lsp-plan's plan/verify presentation (flags -> request, human text, SVG); no planner code.
add_library(lsp_plan_client plan_args.cpp plan_explanation.cpp plan_format.cpp plan_svg.cpp execute_svg.cpp)
target_include_directories(lsp_plan_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_plan_client PUBLIC nlohmann_json::nlohmann_json)

# Skills and domains come from lsp_store and lsp_pddl when those are built; without them the daemon
# still serves, and refuses model or domain files it cannot validate.
add_library(lsp_planner_service planner_state.cpp planner_methods.cpp plan_client.cpp)
target_link_libraries(lsp_planner_service PUBLIC lsp_rpc lsp_plan_client)
if(TARGET lsp_store)
  target_link_libraries(lsp_planner_service PUBLIC lsp_store)
  target_compile_definitions(lsp_planner_service PUBLIC LSP_HAVE_STORE=1)
endif()
if(TARGET lsp_pddl)
  target_link_libraries(lsp_planner_service PUBLIC lsp_pddl)
  target_compile_definitions(lsp_planner_service PUBLIC LSP_HAVE_PDDL=1)
endif()
# plan / verify: the planner core with its service (which needs common/policy for verification).
if(TARGET lsp_planner AND TARGET lsp_policy AND TARGET lsp_store AND TARGET lsp_pddl)
  target_link_libraries(lsp_planner_service PUBLIC lsp_planner lsp_execution)
  target_compile_definitions(lsp_planner_service PUBLIC LSP_HAVE_PLANNER=1)
endif()

# Socket activation and readiness for systemd, when libsystemd is there (optional).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBSYSTEMD IMPORTED_TARGET libsystemd)
endif()
add_executable(lsp-plannerd lsp_plannerd_main.cpp service_manager.cpp)
target_link_libraries(lsp-plannerd PRIVATE lsp_planner_service CLI11::CLI11)
if(LIBSYSTEMD_FOUND)
  target_link_libraries(lsp-plannerd PRIVATE PkgConfig::LIBSYSTEMD)
  target_compile_definitions(lsp-plannerd PRIVATE LSP_HAVE_SYSTEMD=1)
else()
  message(STATUS "lsp-plannerd: libsystemd not found, built without socket activation and sd_notify")
  target_compile_definitions(lsp-plannerd PRIVATE LSP_HAVE_SYSTEMD=0)
endif()

add_executable(lsp-plan lsp_plan_main.cpp)
target_link_libraries(lsp-plan PRIVATE lsp_planner_service CLI11::CLI11)
