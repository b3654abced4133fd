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
/// `lsp-bench values`: stored V against exact lattice value iteration or long Monte-Carlo returns.
void add_values_bench(CLI::App& app);

}  // namespace lsp::trainer
