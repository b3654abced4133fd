// Without libtorch the Table I batch has no SAC / PPO jobs (make_jobs leaves them out and says so).
namespace lsp::trainer::table1 {

void register_rl_executor() {}
bool rl_built() { return false; }

}  // namespace lsp::trainer::table1
