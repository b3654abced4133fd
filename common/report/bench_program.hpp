#pragma once
// The front of a benchmark program: a CLI11 app with --log-level, the subcommands its caller adds,
// one of them required; tables on stdout, progress and errors on stderr (exit 1 on an error).

#include <exception>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/base/allocator.hpp"

namespace lsp::report {

inline int run_bench_program(const std::string& name, const std::string& description, const std::function<void(CLI::App&)>& add_commands,
                             int argc, char** argv) {
  keep_freed_memory();
  spdlog::set_default_logger(spdlog::stderr_color_mt(name));
  CLI::App app{name + ": " + description + " (tables on stdout, progress on stderr)"};
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "stderr verbosity: trace, debug, info, warn, error, off (default info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
  app.require_subcommand(1);
  add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace lsp::report
