#include "trainer/lsp_train/physics_eval.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <random>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "common/policy/rollout.hpp"
#include "common/sim/skill_execution.hpp"
#include "common/sim/support_guard.hpp"
#include "common/sim/domain_scene.hpp"
#include "common/sim/skill_trial.hpp"
#include "trainer/ttpi/metrics.hpp"

namespace lsp::trainer {

std::filesystem::path domain_for_skill(const std::filesystem::path& domains, const std::string& skill) {
  std::vector<std::filesystem::path> dirs;
  if (std::filesystem::is_directory(domains))
    for (const auto& e : std::filesystem::directory_iterator(domains))
      if (std::filesystem::exists(e.path() / "geometry.json")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) {
    std::ifstream in(d / "geometry.json");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("operators") || !j["operators"].is_object()) continue;
    for (const auto& [name, op] : j["operators"].items())
      if (op.is_object() && op.value("skill", "") == skill) return d;
  }
  throw std::invalid_argument("--physics: no domain under " + domains.string() + " has an operator running skill '" + skill + "'; give --domain");
}

PhysicsEvalResult physics_eval(const policy::SkillModel& model, const PhysicsEvalConfig& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const skills::Skill& skill = *model.skill;
  const sim::SceneSpec scene = sim::domain_scene_file(c.domain / "geometry.json");
  std::mt19937_64 rng(c.seed);
  const policy::PolicyFunction pol = model.policy_function();
  // In MuJoCo as plan execution runs it: the stored policy with the segment's support guard.
  const sim::SkillExecution& mapping = sim::skill_execution(skill.name());
  const sim::SegmentPolicy guarded = [&model, &mapping](const sim::SimWorld& w, const sim::SegmentGoal& g) {
    return model.policy_function(sim::support_guard(w, mapping, g));
  };
  const double horizon_s = c.horizon_steps * skill.dt();
  // Starts are drawn one at a time until `starts` of them can be shown in the scene (the skill's box
  // is larger than the table), at most kDraws per wanted start.
  constexpr int kDraws = 50;
  PhysicsEvalResult r;
  r.domain = c.domain.filename().string();
  std::vector<sim::TrialOutcome>& trials = r.trials;
  auto last = t0;
  while (static_cast<int>(trials.size()) < c.starts && r.drawn < kDraws * c.starts) {
    const tt::PointBatch start = sample_states(skill.state_grid(), 1, c.start_fraction, rng);
    ++r.drawn;
    sim::TrialOutcome one = sim::trial_skill(skill, guarded, scene, start, horizon_s).front();
    if (one.staged) {
      // Keep the trajectory of failures only (a few MB over 200 starts otherwise).
      if (one.success) one.samples.clear();
      trials.push_back(std::move(one));
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() > 5.0) {
      const double el = std::chrono::duration<double>(now - t0).count();
      const int n = static_cast<int>(trials.size());
      spdlog::info("{} in MuJoCo: {}/{} starts ({} drawn), ETA {:.0f} s", skill.name(), n, c.starts, r.drawn,
                   n > 0 ? el / n * (c.starts - n) : 0.0);
      last = now;
    }
  }
  r.starts = c.starts;
  tt::PointBatch staged(static_cast<Eigen::Index>(trials.size()), skill.state_grid().dims());
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    staged.row(static_cast<Eigen::Index>(i)) = trials[i].start.transpose();
    which.push_back(i);
    ++r.ends[trials[i].end];
    r.sim_s += trials[i].sim_s;
  }
  r.staged = static_cast<int>(which.size());
  if (r.staged > 0) {
    policy::RolloutConfig rc;
    rc.steps = c.horizon_steps;
    const policy::RolloutResult analytic = policy::rollout(skill, pol, staged, rc);
    int a = 0, m = 0;
    r.analytic_final = analytic.final_state;
    for (std::size_t k = 0; k < which.size(); ++k) {
      const bool ao = analytic.success(static_cast<Eigen::Index>(k)), mo = trials[which[k]].success;
      r.analytic_ok.push_back(ao);
      a += ao, m += mo;
      r.analytic_only += ao && !mo;
      r.physics_only += mo && !ao;
    }
    r.analytic_success = static_cast<double>(a) / r.staged;
    r.physics_success = static_cast<double>(m) / r.staged;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace lsp::trainer
