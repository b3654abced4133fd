# lsp_rpc: generic JSON-RPC 2.0 over a Unix socket: framing, dispatch, errors, params helpers, stats,
# server, worker pool, signals, client. Knows nothing of planning.
add_library(lsp_rpc
  dispatcher.cpp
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
target_link_libraries(lsp_rpc PUBLIC lsp_base nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
