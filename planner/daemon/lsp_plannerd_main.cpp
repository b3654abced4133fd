// lsp-plannerd: loads the skill store and the domains, then serves JSON-RPC 2.0 on a Unix socket
// until SIGTERM/SIGINT. Exit codes: 0 clean stop, 1 could not start, 2 bad flags.

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/base/allocator.hpp"
#include "planner/rpc/dispatcher.hpp"
#include "planner/daemon/planner_methods.hpp"
#include "planner/daemon/planner_state.hpp"
#include "planner/daemon/service_manager.hpp"
#include "planner/rpc/rpc_server.hpp"
#include "planner/rpc/signal_pipe.hpp"
#include "planner/rpc/snapshot.hpp"

int main(int argc, char** argv) {
  using namespace lsp::planner;
  lsp::keep_freed_memory();
  CLI::App app{"lsp-plannerd: serves plans from the trained skill library as JSON-RPC 2.0 (one JSON object per "
               "line) on a Unix stream socket of mode 0600. SIGTERM/SIGINT: finish requests in flight, remove the "
               "socket, exit 0. SIGHUP: reload the store and the domains. Under systemd: accepts a socket-activated listening "
               "socket and reports READY=1 / RELOADING=1 (Type=notify; units in scripts/systemd/).\nExit codes: 0 clean stop, 1 could not "
               "start (bad file, socket in use), 2 bad flags."};
  PlannerStateOptions load;
  ServerConfig server;
  DispatcherConfig dispatch;
  std::string store_dir, domains_dir, log_level = "info";
  app.add_option("--store", store_dir, "Directory of trained skill models <skill>.h5; every file is loaded and "
                                       "validated at start (may be empty)")
      ->required()->check(CLI::ExistingDirectory);
  app.add_option("--domains", domains_dir, "Directory of domains, one sub-directory each with domain.pddl and "
                                           "optionally problem.pddl (may be empty)")
      ->required()->check(CLI::ExistingDirectory);
  app.add_option("--socket", server.socket_path, "Path of the Unix socket to create (mode 0600; at most 107 bytes). "
                                                 "A stale socket of a dead daemon is replaced; a live one is refused. "
                                                 "Required unless systemd passes a listening socket (socket activation)");
  app.add_option("--threads", server.threads, "Worker threads serving requests, 1-256")
      ->check(CLI::Range(1, 256))->capture_default_str();
  app.add_option("--log-level", log_level, "Log level on stderr: trace|debug|info|warn|error|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))->capture_default_str();
  app.add_option("--max-message", server.max_message_bytes, "Longest request line in bytes (newline excluded), "
                                                            "1024-1073741824; a longer one gets an error and is "
                                                            "discarded up to its newline without being buffered")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30))->capture_default_str();
  app.add_option("--value-round", load.value_round, "Relative accuracy (Frobenius, of the whole grid) each skill's value "
                                                    "function is SVD-rounded to for planning, [0, 1); 0 plans with V as "
                                                    "stored. Lower ranks make every objective evaluation cheaper; the "
                                                    "store and the policies keep the full tensors")
      ->check(CLI::Range(0.0, 0.999999))->capture_default_str();
  std::string optimizer_options;
  app.add_option("--optimizer-options", optimizer_options, "Config overrides of the optimisers for every plan, a JSON object "
                                                           "{optimizer: {field: value}}, e.g. '{\"cem-md\": {\"population\": 500}}' "
                                                           "(fields and ranges: lsp-plan-bench optimizers --help); default none");
  app.add_flag("--allow-partial", load.allow_partial, "Start (and reload) even if some model or domain files fail "
                                                      "to load: skip and report them (default: refuse to start)");
  app.add_option("--idle-timeout-ms", server.idle_timeout_ms, "Close a connection that has no request in flight and "
                                                              "has sent or received nothing for this long, in ms, "
                                                              "1-86400000 (also ends half-sent lines)")
      ->check(CLI::Range(1, 86'400'000))->capture_default_str();
  app.add_option("--line-timeout-ms", server.line_timeout_ms, "Close a connection whose request line is not complete "
                                                              "this long after its first byte, however slowly it "
                                                              "arrives, in ms, 1-86400000")
      ->check(CLI::Range(1, 86'400'000))->capture_default_str();
  app.add_option("--max-connections", server.max_connections, "Connections served at once, 1-4096; when all are taken "
                                                              "a new client replaces the one waiting longest without "
                                                              "a complete request, or gets -32004 if all are busy")
      ->check(CLI::Range(1, 4096))->capture_default_str();
  app.add_option("--default-deadline-ms", dispatch.default_deadline_ms, "Deadline of a request that does not set "
                                                                        "params.deadline_ms, in ms from receipt, "
                                                                        "1-3600000")
      ->check(CLI::Range(1, Dispatcher::max_deadline_ms))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("lsp-plannerd"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  load.store_dir = store_dir;
  load.domains_dir = domains_dir;
  if (!optimizer_options.empty()) {
    load.optimizer_options = nlohmann::json::parse(optimizer_options, nullptr, false);
    try {
      if (load.optimizer_options.is_discarded()) throw std::invalid_argument("not JSON: " + optimizer_options);
      check_optimizer_options(load.optimizer_options);
    } catch (const std::exception& e) {
      spdlog::error("--optimizer-options: {}", e.what());
      return 2;
    }
  }

  try {
    server.listen_fd = inherited_listen_fd();
    if (server.listen_fd < 0 && server.socket_path.empty()) {
      spdlog::error("--socket is required (no socket was passed by socket activation)");
      return 2;
    }
    SignalPipe signals;  // first: a SIGTERM during loading is queued, not fatal
    Snapshot<PlannerState> state;
    state.set(load_planner_state(load, 1));
    Dispatcher dispatcher(dispatch);
    add_planner_methods(dispatcher, state);
    // Reloads are serialised by the server; a failed load throws before set(), keeping the old state.
    // The service manager hears RELOADING=1 before a reload and READY=1 after it, failed or not.
    const ReloadHook reload = [&state, &load] {
      notify_service_manager("RELOADING=1");
      try {
        auto next = load_planner_state(load, state.get()->generation + 1);
        check_reload(*state.get(), *next);
        nlohmann::json summary = load_summary(*next);
        state.set(std::move(next));
        notify_service_manager("READY=1\nSTATUS=serving generation " + std::to_string(state.get()->generation));
        return summary;
      } catch (const std::exception& e) {
        notify_service_manager(std::string("READY=1\nSTATUS=reload failed, serving the previous state: ") + e.what());
        throw;
      }
    };
    RpcServer rpc(server, dispatcher, reload);
    if (server.listen_fd >= 0) spdlog::info("socket activation: serving the inherited socket '{}'", rpc.socket_path());
    notify_service_manager("READY=1\nSTATUS=serving generation " + std::to_string(state.get()->generation));
    rpc.run(&signals);
    notify_service_manager("STOPPING=1");
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
