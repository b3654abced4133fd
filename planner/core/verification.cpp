#include "planner/core/verification.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "common/base/text.hpp"
#include "common/skills/registry.hpp"

namespace lsp::planner {
namespace {

// Steps between two polls of the stop callback: a few milliseconds of rollout.
constexpr int steps_per_poll = 50;

// Rolls x forward by `steps` steps in chunks, polling stop between them (the chunks give the same
// states as one rollout: the simulator and the policy are deterministic, the noise stream is drawn in
// the same order). False if stopped; success is the skill's test on the last state.
bool advance(const skills::Skill& skill, const policy::PolicyFunction& pol, tt::PointBatch& x, int steps,
             const std::function<bool()>& stop, bool& success) {
  policy::RolloutConfig rc;
  rc.block = 1;
  for (int done = 0; done < steps;) {
    if (stop && stop()) return false;
    rc.steps = std::min(steps_per_poll, steps - done);
    const policy::RolloutResult r = policy::rollout(skill, pol, x, rc);
    x = r.final_state;
    success = r.success(0);
    done += rc.steps;
  }
  return true;
}

}  // namespace

ExecutorMap executors_from(const std::map<std::string, policy::SkillModel>& models) {
  ExecutorMap m;
  for (const auto& [name, model] : models) m[name] = {model.skill.get(), model.policy_function()};
  return m;
}

Verification verify_solution(const DomainGeometry& geometry, const Solution& solution, const ExecutorMap& executors,
                             const VerifyConfig& config) {
  if (config.steps < 1 || config.steps > max_verify_steps)
    throw std::invalid_argument(outside_message("verify.steps", config.steps, 1, max_verify_steps));
  if (!(config.observation_noise >= 0)) throw std::invalid_argument("verify.observation_noise: must be >= 0");
  if (!std::isfinite(config.disturbance_m)) throw std::invalid_argument("verify.disturbance_m: must be finite");
  const Evaluation& ev = solution.evaluation;
  Verification out;
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double last = 0.0;
  for (std::size_t k = 0; k < ev.segment_states.size(); ++k) {
    const std::string& skill = ev.skills[k];
    const auto it = executors.find(skill);
    if (it == executors.end()) throw std::invalid_argument("verify: no policy for skill '" + skill + "' (step " + std::to_string(k) + ")");
    const SkillExecutor& ex = it->second;
    const skills::SkillRecord& record = skills::skill_record(skill);
    StepCheck sc;
    sc.action = k < solution.actions.size() ? solution.actions[k] : skill;
    sc.skill = skill;
    sc.success = true;
    // One start per rollout, one block: the noisy policy below is then called from one thread only.
    policy::PolicyFunction pol = ex.policy;
    if (config.observation_noise > 0) {
      pol = [&, base = ex.policy](const tt::PointBatch& x, tt::PointBatch& u) {
        tt::PointBatch noisy = x;
        const int d = static_cast<int>(x.cols());
        // Noise on the observed coordinates only (not on the push face, the pusher gap or the pivot goal).
        for (Eigen::Index p = 0; p < x.rows(); ++p)
          for (int c : record.observed_columns)
            if (c < d) noisy(p, c) += config.observation_noise * normal(rng);
        base(noisy, u);
      };
    }
    for (const Eigen::VectorXd& start : ev.segment_states[k]) {
      tt::PointBatch x = start.transpose();
      bool success = false;
      bool completed = true;
      if (config.disturbance_step >= 0 && config.disturbance_step < config.steps) {
        const int before = std::max(1, config.disturbance_step);
        completed = advance(*ex.skill, pol, x, before, config.stop, success);
        for (int c : record.position_columns) x(0, c) += config.disturbance_m;
        if (completed && config.steps > before) completed = advance(*ex.skill, pol, x, config.steps - before, config.stop, success);
      } else {
        completed = advance(*ex.skill, pol, x, config.steps, config.stop, success);
      }
      if (!completed) {
        out.interrupted = true;
        return out;
      }
      sc.success = sc.success && success;
      sc.residual = std::max(sc.residual, record.residual(x.row(0)));
    }
    last = sc.residual;
    out.steps.push_back(sc);
  }
  out.final_error = ev.final_error + last;
  const double thr = config.error_threshold > 0 ? config.error_threshold : geometry.success_error;
  bool all = true;
  for (const auto& s : out.steps) all = all && s.success;
  out.verified = all && out.final_error < thr;
  return out;
}

}  // namespace lsp::planner
