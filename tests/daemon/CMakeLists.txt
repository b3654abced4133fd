# Daemon tests: framing and dispatch as units; the real lsp-plannerd and lsp-plan over a real socket.
lsp_add_test(test_daemon_units SOURCES test_line_framer.cpp test_dispatcher.cpp test_rpc_server.cpp daemon_harness.cpp
  LIBS lsp_rpc lsp_load)
target_compile_definitions(test_daemon_units PRIVATE LSP_PLANNERD_PATH="" LSP_PLAN_PATH="")

lsp_add_test(test_daemon_integration SOURCES test_plannerd.cpp daemon_harness.cpp LIBS lsp_rpc lsp_store)
target_compile_definitions(test_daemon_integration PRIVATE
  LSP_PLANNERD_PATH="$<TARGET_FILE:lsp-plannerd>" LSP_PLAN_PATH="$<TARGET_FILE:lsp-plan>")
add_dependencies(test_daemon_integration lsp-plannerd lsp-plan)

# lsp-plan plan/verify: flags, the human formatter and the SVG on fixed results; the real client
# against a real daemon with a tiny store trained by lsp-train.
lsp_add_test(test_plan_client SOURCES test_plan_client.cpp daemon_harness.cpp LIBS lsp_plan_client lsp_rpc)
target_compile_definitions(test_plan_client PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains"
  LSP_PLANNERD_PATH="$<TARGET_FILE:lsp-plannerd>" LSP_PLAN_PATH="$<TARGET_FILE:lsp-plan>"
  LSP_TRAIN_PATH="$<TARGET_FILE:lsp-train>")
add_dependencies(test_plan_client lsp-plannerd lsp-plan lsp-train)
# Python suites (pytest from Debian's python3-pytest, for /usr/bin/python3): lsp-plannerd under
# systemd's protocols, and the Python client against the real daemon with a tiny trained store.
find_program(LSP_PYTEST_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LSP_PYTEST_PYTHON)
  execute_process(COMMAND ${LSP_PYTEST_PYTHON} -c "import pytest" RESULT_VARIABLE lsp_no_pytest OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT LSP_PYTEST_PYTHON OR lsp_no_pytest)
  message(STATUS "tests: /usr/bin/python3 with pytest not found (apt-get install python3-pytest): Python tests not added")
else()
  set(lsp_pytest ${LSP_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider)
  set(lsp_pytest_env PYTHONDONTWRITEBYTECODE=1 LSP_SOURCE_DIR=${PROJECT_SOURCE_DIR} LSP_BUILD_DIR=${PROJECT_BINARY_DIR}
      LSP_PLANNERD=$<TARGET_FILE:lsp-plannerd> LSP_DOMAINS_DIR=${PROJECT_SOURCE_DIR}/models/domains)
  add_test(NAME test_daemon_systemd COMMAND ${lsp_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_systemd.py)
  set_tests_properties(test_daemon_systemd PROPERTIES ENVIRONMENT "${lsp_pytest_env}")
  add_test(NAME test_python_client COMMAND ${lsp_pytest} ${PROJECT_SOURCE_DIR}/planner/client/python/tests)
  set_tests_properties(test_python_client PROPERTIES ENVIRONMENT "${lsp_pytest_env};LSP_TRAIN=$<TARGET_FILE:lsp-train>")
endif()
# The bounded request path, a store lacking a skill and anytime results: the real daemon planning and
# verifying with a synthetic store written by the test (no training).
lsp_add_test(test_daemon_planning SOURCES test_plannerd_planning.cpp daemon_harness.cpp LIBS lsp_rpc lsp_planner)
target_compile_definitions(test_daemon_planning PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains"
  LSP_PLANNERD_PATH="$<TARGET_FILE:lsp-plannerd>" LSP_PLAN_PATH="$<TARGET_FILE:lsp-plan>")
add_dependencies(test_daemon_planning lsp-plannerd lsp-plan)
