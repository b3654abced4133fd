#pragma once
// The lsp-bench subcommands. Each add_* function adds one subcommand (its flags and the code it runs)
// to the program; a subcommand prints its table on stdout and its progress on stderr.

namespace CLI {
class App;
}

namespace lsp::trainer {

/// `lsp-bench tt`: TT-cross accuracy, evaluations and time on analytic functions.
void add_tt_bench(CLI::App& app);

/// `lsp-bench skills`: paper Table I (TTPI vs SAC / PPO: success rate, value prediction, training time).
void add_skills_bench(CLI::App& app);
/// `lsp-bench optimizers`: paper Table II (TTGO, random shooting, CEM-MD on the three domains).
void add_optimizers_bench(CLI::App& app);
/// `lsp-bench planners`: paper Table III (LSP vs the STAP-style baseline).
void add_planners_bench(CLI::App& app);
/// `lsp-bench daemon`: lsp-plannerd throughput and latency under 1, 4 and 16 concurrent clients.
void add_daemon_bench(CLI::App& app);

}  // namespace lsp::trainer
