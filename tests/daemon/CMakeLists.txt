# Daemon tests: framing and dispatch as units; the real lsp-plannerd and lsp-plan over a real socket.
if(TARGET lsp_rpc)
  lsp_add_test(test_daemon_units SOURCES test_line_framer.cpp test_dispatcher.cpp test_rpc_server.cpp daemon_harness.cpp
    LIBS lsp_rpc)
  target_compile_definitions(test_daemon_units PRIVATE LSP_PLANNERD_PATH="" LSP_PLAN_PATH="")
endif()
if(TARGET lsp-plannerd AND TARGET lsp-plan)
  lsp_add_test(test_daemon_integration SOURCES test_plannerd.cpp daemon_harness.cpp LIBS lsp_rpc)
  target_compile_definitions(test_daemon_integration PRIVATE
    LSP_PLANNERD_PATH="$<TARGET_FILE:lsp-plannerd>" LSP_PLAN_PATH="$<TARGET_FILE:lsp-plan>")
  add_dependencies(test_daemon_integration lsp-plannerd lsp-plan)
  if(TARGET lsp_store)
    target_link_libraries(test_daemon_integration PRIVATE lsp_store)
    target_compile_definitions(test_daemon_integration PRIVATE LSP_TEST_HAVE_STORE=1)
  endif()
endif()
