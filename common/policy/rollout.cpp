#include "common/policy/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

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
      // Rows still moving (block-local indices) and their workspace; a row whose step left its state
      // unchanged bit for bit rests there for good: the policy is a function of the state, so the same
      // action, reward and state repeat, and the rest of its return is a geometric sum. Why: most
      // rollouts of a trained policy reach their goal long before the horizon and then stand still.
      std::vector<Eigen::Index> moving(static_cast<std::size_t>(m));
      for (Eigen::Index i = 0; i < m; ++i) moving[static_cast<std::size_t>(i)] = i;
      tt::PointBatch x = starts.middleRows(first, m);
      tt::PointBatch u(m, da), x_next(m, ds);
      Eigen::VectorXd r(m), ret = Eigen::VectorXd::Zero(m);
      skills::BoolArray ok(m), reached(m), final_ok(m);
      tt::PointBatch final_x(m, ds);
      skill.success(x, ok);
      reached = ok;
      double discount = 1.0;
      std::vector<Eigen::Index> still;  // this step's rows that keep moving (block-local positions)
      still.reserve(moving.size());
      for (int t = 0; t < config.steps && !moving.empty(); ++t) {
        const Eigen::Index k = static_cast<Eigen::Index>(moving.size());
        policy(x, u);
        if (u.rows() != k || u.cols() != da)
          throw std::invalid_argument("rollout: policy returned a " + std::to_string(u.rows()) + " x " + std::to_string(u.cols()) +
                                      " action batch, expected " + std::to_string(k) + " x " + std::to_string(da));
        skill.reward(x, u, r);
        skill.step(x, u, x_next);
        skill.success(x_next, ok);
        const int left = config.steps - t - 1;  // steps after this one
        const double tail = left == 0 ? 0.0 : (gamma == 1.0 ? left : gamma * (1.0 - std::pow(gamma, left)) / (1.0 - gamma));
        still.clear();
        for (Eigen::Index i = 0; i < k; ++i) {
          const Eigen::Index q = moving[static_cast<std::size_t>(i)];
          ret(q) += discount * r(i);
          reached(q) = reached(q) || ok(i);
          if (left > 0 && x_next.row(i) == x.row(i)) {
            ret(q) += discount * tail * r(i);
            final_x.row(q) = x_next.row(i);
            final_ok(q) = ok(i);
          } else {
            still.push_back(i);
          }
        }
        discount *= gamma;
        if (static_cast<Eigen::Index>(still.size()) == k) {
          x.swap(x_next);
          continue;
        }
        // Some rows came to rest: keep the moving ones only.
        tt::PointBatch kept(static_cast<Eigen::Index>(still.size()), ds);
        std::vector<Eigen::Index> next_moving(still.size());
        for (std::size_t j = 0; j < still.size(); ++j) {
          kept.row(static_cast<Eigen::Index>(j)) = x_next.row(still[j]);
          next_moving[j] = moving[static_cast<std::size_t>(still[j])];
        }
        x = std::move(kept);
        moving = std::move(next_moving);
        u.resize(x.rows(), da);
        x_next.resize(x.rows(), ds);
        r.resize(x.rows());
        ok.resize(x.rows());
      }
      // Rows that moved until the horizon: their state after the last step.
      if (!moving.empty()) {
        skill.success(x, ok);
        for (std::size_t j = 0; j < moving.size(); ++j) {
          final_x.row(moving[j]) = x.row(static_cast<Eigen::Index>(j));
          final_ok(moving[j]) = ok(static_cast<Eigen::Index>(j));
        }
      }
      out.success.segment(first, m) = final_ok;
      out.reached.segment(first, m) = reached;
      out.discounted_return.segment(first, m) = ret;
      out.final_state.middleRows(first, m) = final_x;
    } catch (...) {
#pragma omp critical(lsp_rollout_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace lsp::policy
