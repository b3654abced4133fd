#pragma once
// The lsp-plan-bench subcommands. Each add_* function adds one subcommand (its flags and the code it
// runs) to the program; a subcommand prints its table on stdout and its progress on stderr.

namespace CLI {
class App;
}

namespace lsp::planner {

/// `lsp-plan-bench optimizers`: paper Table II (TTGO, random shooting, CEM-MD on the three domains).
void add_optimizers_bench(CLI::App& app);
/// `lsp-plan-bench planners`: paper Table III (LSP vs the STAP-style baseline).
void add_planners_bench(CLI::App& app);
/// `lsp-plan-bench execute`: plans executed in MuJoCo under model mismatch, a push and noise, replanning off and on.
void add_execute_bench(CLI::App& app);
/// `lsp-plan-bench daemon`: lsp-plannerd throughput and latency under 1, 4 and 16 concurrent clients.
void add_daemon_bench(CLI::App& app);

}  // namespace lsp::planner
