// lsp-plan-bench: benchmarks of the planner. A thin front: every subcommand registers itself below.
#include "common/report/bench_program.hpp"
#include "planner/bench/commands.hpp"

int main(int argc, char** argv) {
  return lsp::report::run_bench_program(
      "lsp-plan-bench", "benchmarks of the planner",
      [](CLI::App& app) {
        // One registration line per subcommand.
        lsp::planner::add_optimizers_bench(app);
        lsp::planner::add_planners_bench(app);
        lsp::planner::add_daemon_bench(app);
        lsp::planner::add_execute_bench(app);
      },
      argc, argv);
}
