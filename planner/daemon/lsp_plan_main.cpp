// lsp-plan: command-line client of lsp-plannerd. Exit codes: 0 ok, 1 the daemon answered with an
// error, 2 bad flags or input, 3 cannot connect, 4 no reply in time or the connection broke.

#include <iostream>

#include <CLI/CLI.hpp>

#include "planner/daemon/plan_client.hpp"

int main(int argc, char** argv) {
  using namespace lsp::planner;
  CLI::App app{"lsp-plan: asks lsp-plannerd for plans, skills, domains and status over its Unix socket.\n"
               "Exit codes: 0 ok, 1 the daemon replied with an error, 2 bad flags or input, 3 cannot connect, "
               "4 no reply within --timeout-ms or the connection broke."};
  app.require_subcommand(1);
  app.fallthrough();  // --socket and --timeout-ms may follow the subcommand
  ClientOptions options;
  app.add_option("--socket", options.socket_path, "Path of lsp-plannerd's socket (or env LSP_PLANNERD_SOCKET)")
      ->envname("LSP_PLANNERD_SOCKET")->required();
  app.add_option("--timeout-ms", options.timeout_ms, "How long to wait for the reply, in ms, 1-3600000")
      ->check(CLI::Range(1, 3'600'000))->capture_default_str();
  app.add_option("--wait-ms", options.connect_wait_ms, "Keep retrying to connect for this long, in ms, 0-3600000 "
                                                       "(0: one attempt); for scripts that just started the daemon")
      ->check(CLI::Range(0, 3'600'000))->capture_default_str();

  auto* status = app.add_subcommand("status", "Uptime, requests served, errors, latency percentiles");
  status->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* skills = app.add_subcommand("skills", "Loaded skill models with their metadata and metrics");
  skills->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* domains = app.add_subcommand("domains", "Loaded PDDL domains");
  domains->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  auto* reload = app.add_subcommand("reload", "Load the store and the domains again (the old state stays if it fails)");
  reload->add_flag("--json", options.json, "Print the daemon's result JSON unchanged");
  std::string load_method = "status", load_params = "{}";
  int load_clients = 16, load_requests = 100;
  auto* load = app.add_subcommand("load", "Load test: concurrent clients send the same request back to back; "
                                          "prints throughput (requests/s) and round-trip latency percentiles");
  load->add_option("--method", load_method, "Method to call")->capture_default_str();
  load->add_option("--params", load_params, "Its params, a JSON object")->capture_default_str();
  load->add_option("--clients", load_clients, "Concurrent connections, 1-1024")
      ->check(CLI::Range(1, 1024))->capture_default_str();
  load->add_option("--requests", load_requests, "Requests per client, 1-10000000")
      ->check(CLI::Range(1, 10'000'000))->capture_default_str();
  load->add_flag("--json", options.json, "Print the report as JSON");
  std::string raw_method;
  auto* raw = app.add_subcommand("raw", "Send a request read from stdin and print the whole response. Without "
                                        "METHOD stdin is a complete JSON-RPC request (or batch), sent unchanged; "
                                        "with METHOD stdin holds its params (empty: none)");
  raw->add_option("METHOD", raw_method, "Method to call with stdin as params");
  // plan, verify: the planner core adds its subcommands here, each calling a run_* function.

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : exit_code::usage;
  }
  if (status->parsed()) return run_status(options, std::cout, std::cerr);
  if (skills->parsed()) return run_skills(options, std::cout, std::cerr);
  if (domains->parsed()) return run_domains(options, std::cout, std::cerr);
  if (reload->parsed()) return run_reload(options, std::cout, std::cerr);
  if (load->parsed())
    return run_load_command(options, load_method, load_params, load_clients, load_requests, std::cout, std::cerr);
  if (raw->parsed()) return run_raw(options, raw_method, std::cin, std::cout, std::cerr);
  return exit_code::usage;
}
