#include "common/policy/rollout.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>

namespace lsp::policy {

double RolloutResult::success_rate() const {
  if (success.size() == 0) return 0.0;
  return static_cast<double>(success.count()) / static_cast<double>(success.size());
}

RolloutResult rollout(const skills::Skill& skill, const PolicyFunction& policy, const tt::PointBatch& starts, const RolloutConfig& config) {
  if (config.steps < 1 || config.steps > 10000000)
    throw std::invalid_argument("RolloutConfig.steps = " + std::to_string(config.steps) + " is out of range; allowed [1, 10000000]");
  if (config.block < 1 || config.block > 1000000)
    throw std::invalid_argument("RolloutConfig.block = " + std::to_string(config.block) + " is out of range; allowed [1, 1000000]");
  const int ds = skill.state_grid().dims();
  const int da = skill.action_grid().dims();
  if (starts.cols() != ds)
    throw std::invalid_argument("rollout: start batch has " + std::to_string(starts.cols()) + " columns, skill '" + skill.name() +
                                "' has " + std::to_string(ds) + " state dimensions");
  if (!policy) throw std::invalid_argument("rollout: empty policy function");

  const Eigen::Index n = starts.rows();
  RolloutResult out;
  out.success = skills::BoolArray::Constant(n, false);
  out.reached = skills::BoolArray::Constant(n, false);
  out.discounted_return = Eigen::VectorXd::Zero(n);
  out.final_state = starts;
  if (n == 0) return out;

  const Eigen::Index blocks = (n + config.block - 1) / config.block;
  const double gamma = skill.gamma();
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1)
  for (Eigen::Index b = 0; b < blocks; ++b) {
    try {
      const Eigen::Index first = b * config.block;
      const Eigen::Index m = std::min<Eigen::Index>(config.block, n - first);
      // Per-block workspace, allocated once and reused across the T steps.
      tt::PointBatch x = starts.middleRows(first, m);
      tt::PointBatch u(m, da), x_next(m, ds);
      Eigen::VectorXd r(m), ret = Eigen::VectorXd::Zero(m);
      skills::BoolArray ok(m), reached(m);
      skill.success(x, ok);
      reached = ok;
      double discount = 1.0;
      for (int t = 0; t < config.steps; ++t) {
        policy(x, u);
        if (u.rows() != m || u.cols() != da)
          throw std::invalid_argument("rollout: policy returned a " + std::to_string(u.rows()) + " x " + std::to_string(u.cols()) +
                                      " action batch, expected " + std::to_string(m) + " x " + std::to_string(da));
        skill.reward(x, u, r);
        ret += discount * r;
        discount *= gamma;
        skill.step(x, u, x_next);
        x.swap(x_next);
        skill.success(x, ok);
        reached = reached || ok;
      }
      out.success.segment(first, m) = ok;
      out.reached.segment(first, m) = reached;
      out.discounted_return.segment(first, m) = ret;
      out.final_state.middleRows(first, m) = x;
    } catch (...) {
#pragma omp critical(lsp_rollout_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace lsp::policy
