// lsp-bench: benchmarks of the TT engine and the skill training (the planner's are lsp-plan-bench). A thin dispatcher: every subcommand registers itself below.
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "trainer/bench/commands.hpp"

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("lsp-bench"));
  CLI::App app{"lsp-bench: benchmarks of the TT engine and of skill training (tables on stdout, progress on stderr); the planner's are in lsp-plan-bench"};
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "stderr verbosity: trace, debug, info, warn, error, off (default info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
  app.require_subcommand(1);

  // One registration line per subcommand.
  lsp::trainer::add_tt_bench(app);
  lsp::trainer::add_skills_bench(app);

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
