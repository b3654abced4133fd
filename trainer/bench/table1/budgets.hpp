#pragma once
// The compute budgets of the Table I batch: per budget name, which TTPI profile trains the TTPI
// rows and how much SAC and PPO get (their profile's transitions, a multiple of TTPI's measured
// time on the same skill and seed, or the paper's minutes), and the paper's Table I cells.

#include <optional>
#include <string>
#include <vector>

namespace lsp::trainer::table1 {

struct Budget {
  std::string name;
  /// TTPI profile of the TTPI rows (and of every method's evaluation settings).
  std::string ttpi_profile;
  /// SAC / PPO profile (sac_profile / ppo_profile): network and algorithm settings, and the
  /// transition budget when no time budget applies.
  std::string rl_profile;
  /// > 0: SAC and PPO get this many times TTPI's training time on the same skill and seed.
  double ttpi_time_factor = 0.0;
  /// True: SAC and PPO get the paper's minutes for the skill and method (Table I).
  bool paper_minutes = false;
  /// True: tiny transition budgets for smoke tests (seconds per job).
  bool tiny = false;
  std::string help;
};

/// quick, equal-time, 10x, paper, tiny.
const std::vector<Budget>& budgets();
/// Throws std::invalid_argument naming the unknown budget and the allowed ones.
const Budget& budget(const std::string& name);

/// One cell of the paper's Table I.
struct PaperCell {
  double success, prediction, minutes;
};
/// The paper's cell for a skill (pick and place are its one "pick/place" row) and method
/// (ttpi, sac, ppo); nullopt when the paper has none.
std::optional<PaperCell> paper_cell(const std::string& skill, const std::string& method);

}  // namespace lsp::trainer::table1
