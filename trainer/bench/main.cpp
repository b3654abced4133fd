// lsp-bench: benchmarks of the TT engine and the skill training (the planner's are lsp-plan-bench). A
// thin front: every subcommand registers itself below.
#include "common/report/bench_program.hpp"
#include "trainer/bench/commands.hpp"

int main(int argc, char** argv) {
  return lsp::report::run_bench_program(
      "lsp-bench", "benchmarks of the TT engine and of skill training; the planner's are in lsp-plan-bench",
      [](CLI::App& app) {
        // One registration line per subcommand.
        lsp::trainer::add_tt_bench(app);
        lsp::trainer::add_skills_bench(app);
        lsp::trainer::add_values_bench(app);
      },
      argc, argv);
}
