#include "trainer/bench/table1/budgets.hpp"

#include <map>
#include <stdexcept>

namespace lsp::trainer::table1 {

const std::vector<Budget>& budgets() {
  static const std::vector<Budget> b = {
      {"quick", "quick", "quick", 0.0, false, false, "TTPI quick profile; SAC/PPO their quick transition budgets"},
      {"equal-time", "quick", "quick", 1.0, false, false, "SAC/PPO get the training time TTPI (quick) took on the same skill and seed"},
      {"10x", "quick", "quick", 10.0, false, false, "SAC/PPO get ten times TTPI's (quick) training time"},
      {"paper", "paper", "paper", 0.0, true, false, "TTPI paper profile; SAC/PPO Stable-Baselines3 settings for the paper's Table I minutes"},
      {"tiny", "tiny", "quick", 0.0, false, true, "smoke test: TTPI tiny profile, a few thousand SAC/PPO transitions"},
  };
  return b;
}

const Budget& budget(const std::string& name) {
  std::string names;
  for (const Budget& b : budgets()) {
    if (b.name == name) return b;
    names += (names.empty() ? "" : ", ") + b.name;
  }
  throw std::invalid_argument("--budget '" + name + "' is unknown; allowed: " + names);
}

std::optional<PaperCell> paper_cell(const std::string& skill, const std::string& method) {
  // Xue et al., Logic-Skill Programming, Table I: success rate, value prediction, training minutes.
  static const std::map<std::string, std::map<std::string, PaperCell>> p = {
      {"push", {{"ttpi", {1.0, 0.85, 5.6}}, {"sac", {0.83, 0.63, 36.3}}, {"ppo", {0.95, 0.61, 44.8}}}},
      {"pivot", {{"ttpi", {1.0, 0.94, 0.9}}, {"sac", {1.0, 0.51, 16.0}}, {"ppo", {1.0, 0.68, 8.7}}}},
      {"pull", {{"ttpi", {1.0, 0.97, 1.1}}, {"sac", {1.0, 0.84, 16.5}}, {"ppo", {1.0, 0.72, 10.7}}}},
      {"pick", {{"ttpi", {1.0, 0.93, 1.67}}, {"sac", {0.98, 0.64, 33.6}}, {"ppo", {1.0, 0.66, 24.6}}}},
      {"place", {{"ttpi", {1.0, 0.93, 1.67}}, {"sac", {0.98, 0.64, 33.6}}, {"ppo", {1.0, 0.66, 24.6}}}}};
  const auto s = p.find(skill);
  if (s == p.end()) return std::nullopt;
  const auto m = s->second.find(method);
  if (m == s->second.end()) return std::nullopt;
  return m->second;
}

}  // namespace lsp::trainer::table1
