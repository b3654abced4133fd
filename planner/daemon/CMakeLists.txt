# lsp-plannerd: lsp_planner_service (the planner's state: store models, PDDL domains and the plan
# service in one snapshot; the skills/domains/plan/verify/execute/scene methods) on the generic lsp_rpc server.
add_library(lsp_planner_service planner_state.cpp planner_methods.cpp)
target_include_directories(lsp_planner_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_planner_service PUBLIC lsp_rpc lsp_store lsp_pddl lsp_planner lsp_execution)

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
