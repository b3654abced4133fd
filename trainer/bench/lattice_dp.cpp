#include "trainer/bench/lattice_dp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

namespace lsp::trainer::bench {
namespace {

// Round-off allowance of a step landing on a node: the moves are sums of a few doubles of order 1.
constexpr double kLand = 1e-9;

int lattice_index(const std::vector<double>& nodes, double x) {
  const auto it = std::lower_bound(nodes.begin(), nodes.end(), x);
  int i = static_cast<int>(it - nodes.begin());
  if (i == static_cast<int>(nodes.size()) || (i > 0 && std::abs(nodes[i - 1] - x) < std::abs(nodes[i] - x))) --i;
  return std::abs(nodes[i] - x) <= kLand ? i : -1;
}

}  // namespace

LatticeDp::LatticeDp(const skills::Skill& skill, const LatticeDpConfig& c) : skill_(&skill) {
  if (c.fixed_nodes < 2 || c.fixed_nodes > 100000)
    throw std::invalid_argument("lattice DP: fixed_nodes = " + std::to_string(c.fixed_nodes) + " is out of range; allowed [2, 100000]");
  if (!(c.tolerance > 0.0 && c.tolerance < 1.0))
    throw std::invalid_argument("lattice DP: tolerance = " + std::to_string(c.tolerance) + " is out of range; allowed (0, 1)");
  const tt::Grid& sg = skill.state_grid();
  const tt::Grid& ag = skill.action_grid();
  const int d = sg.dims();
  const std::string who = "lattice DP of skill '" + skill.name() + "': ";
  if (d > 16) throw LatticeUnavailable(who + std::to_string(d) + " state axes, more than 16");
  for (int k = 0; k < d; ++k)
    if (sg.axis(k).is_categorical()) throw LatticeUnavailable(who + "state axis '" + sg.axis(k).name() + "' is categorical");

  // Every action of the grid, one row each.
  std::vector<int> asz = ag.sizes();
  int na = 1;
  for (int n : asz) na *= n;
  tt::IndexBatch aidx(na, ag.dims());
  for (int a = 0; a < na; ++a) {
    int rest = a;
    for (int j = ag.dims() - 1; j >= 0; --j) aidx(a, j) = rest % asz[j], rest /= asz[j];
  }
  actions_ = ag.values(aidx);

  // Moves of each axis from the middle of the box give the lattice step.
  Eigen::RowVectorXd mid(d);
  for (int k = 0; k < d; ++k) mid(k) = 0.5 * (sg.axis(k).lo() + sg.axis(k).hi());
  tt::PointBatch xs = mid.replicate(na, 1), xn;
  skill.step(xs, actions_, xn);
  nodes_.resize(d);
  for (int k = 0; k < d; ++k) {
    const tt::Axis& ax = sg.axis(k);
    double h = 0.0;
    for (int a = 0; a < na; ++a) {
      const double m = std::abs(xn(a, k) - mid(k));
      if (m > kLand && (h == 0.0 || m < h)) h = m;
    }
    std::vector<double>& nd = nodes_[k];
    if (h == 0.0) {
      for (int i = 0; i < c.fixed_nodes; ++i) nd.push_back(ax.lo() + (ax.hi() - ax.lo()) * i / (c.fixed_nodes - 1));
      continue;
    }
    for (int a = 0; a < na; ++a) {
      const double q = std::abs(xn(a, k) - mid(k)) / h;
      if (std::abs(q - std::round(q)) > 1e-6)
        throw LatticeUnavailable(who + "the moves of axis '" + ax.name() + "' are no integer multiples of its smallest move " +
                                    std::to_string(h));
    }
    const long n = static_cast<long>(std::floor((ax.hi() - ax.lo()) / h + 1e-9));
    for (long j = 0; j <= n; ++j) nd.push_back(ax.lo() + static_cast<double>(j) * h), nd.push_back(ax.hi() - static_cast<double>(j) * h);
    std::sort(nd.begin(), nd.end());
    std::vector<double> u;
    for (double v : nd)
      if (u.empty() || v - u.back() > kLand) u.push_back(v);
    nd = u;
  }
  double total = 1.0;
  for (const auto& nd : nodes_) total *= static_cast<double>(nd.size());
  if (total > static_cast<double>(c.max_states))
    throw LatticeUnavailable(who + "the lattice has " + std::to_string(static_cast<long long>(total)) + " states, more than " +
                             std::to_string(c.max_states));
  stride_.assign(d, 1);
  for (int k = d - 2; k >= 0; --k) stride_[k] = stride_[k + 1] * static_cast<std::int64_t>(nodes_[k + 1].size());
  const std::int64_t ns = stride_[0] * static_cast<std::int64_t>(nodes_[0].size());

  // Per-axis transition tables, stepping from the middle in the other axes.
  move_.resize(d);
  for (int k = 0; k < d; ++k) {
    const int n = static_cast<int>(nodes_[k].size());
    tt::PointBatch x = mid.replicate(static_cast<Eigen::Index>(n) * na, 1), u(static_cast<Eigen::Index>(n) * na, ag.dims());
    for (int i = 0; i < n; ++i) {
      x.block(static_cast<Eigen::Index>(i) * na, k, na, 1).setConstant(nodes_[k][i]);
      u.middleRows(static_cast<Eigen::Index>(i) * na, na) = actions_;
    }
    skill.step(x, u, xn);
    move_[k].resize(static_cast<std::size_t>(n) * na);
    for (Eigen::Index p = 0; p < x.rows(); ++p) {
      const int j = lattice_index(nodes_[k], xn(p, k));
      if (j < 0)
        throw LatticeUnavailable(who + "a step of axis '" + sg.axis(k).name() + "' from " + std::to_string(x(p, k)) + " lands on " +
                                    std::to_string(xn(p, k)) + ", off the lattice");
      move_[k][static_cast<std::size_t>(p)] = j;
    }
  }

  // State and action parts of the reward, and the checks on random lattice states.
  state_reward_.resize(static_cast<std::size_t>(ns));
  const std::int64_t block = 1 << 16;
  for (std::int64_t s0 = 0; s0 < ns; s0 += block) {
    const std::int64_t m = std::min(block, ns - s0);
    tt::PointBatch x(m, d), u = actions_.row(0).replicate(m, 1);
    for (std::int64_t p = 0; p < m; ++p) x.row(p) = state(s0 + p).transpose();
    Eigen::VectorXd r(m);
    skill.reward(x, u, r);
    for (std::int64_t p = 0; p < m; ++p) state_reward_[static_cast<std::size_t>(s0 + p)] = r(p);
  }
  std::mt19937_64 rng(c.seed);
  std::uniform_int_distribution<std::int64_t> pick_state(0, ns - 1);
  std::uniform_int_distribution<int> pick_action(0, na - 1);
  {
    tt::PointBatch x = state(pick_state(rng)).transpose().replicate(na, 1);
    Eigen::VectorXd r(na), r0(na);
    skill.reward(x, actions_, r);
    skill.reward(x, actions_.row(0).replicate(na, 1), r0);
    action_reward_.resize(na);
    for (int a = 0; a < na; ++a) action_reward_[a] = r(a) - r0(a);
  }
  tt::PointBatch x(c.checks, d), u(c.checks, ag.dims());
  std::vector<std::int64_t> cs(c.checks);
  std::vector<int> ca(c.checks);
  for (int p = 0; p < c.checks; ++p) {
    cs[p] = pick_state(rng), ca[p] = pick_action(rng);
    x.row(p) = state(cs[p]).transpose();
    u.row(p) = actions_.row(ca[p]);
  }
  Eigen::VectorXd r(c.checks);
  skill.reward(x, u, r);
  skill.step(x, u, xn);
  double r_max = 0.0;
  for (double v : state_reward_) r_max = std::max(r_max, std::abs(v));
  for (int p = 0; p < c.checks; ++p) {
    const double expect = state_reward_[static_cast<std::size_t>(cs[p])] + action_reward_[ca[p]];
    if (std::abs(r(p) - expect) > 1e-9 * std::max(1.0, r_max))
      throw LatticeUnavailable(who + "the reward is not a state part plus an action part (at a random lattice state)");
    std::int64_t rest = cs[p];
    for (int k = 0; k < d; ++k) {
      const int i = static_cast<int>(rest / stride_[k]);
      rest %= stride_[k];
      if (std::abs(xn(p, k) - nodes_[k][move_[k][static_cast<std::size_t>(i) * na + ca[p]]]) > kLand)
        throw LatticeUnavailable(who + "axis '" + sg.axis(k).name() + "' moves depending on the other axes (dynamics not per axis)");
    }
  }

  // Value iteration from V = 0 (Jacobi sweeps: deterministic in parallel).
  value_.assign(static_cast<std::size_t>(ns), 0.0);
  std::vector<double> fresh(value_.size());
  for (sweeps_ = 1; sweeps_ <= c.max_sweeps; ++sweeps_) {
    double change = 0.0, v_max = 0.0;
#pragma omp parallel for schedule(static) reduction(max : change, v_max)
    for (std::int64_t s = 0; s < ns; ++s) {
      int arg;
      const double v = best(s, &arg);
      change = std::max(change, std::abs(v - value_[static_cast<std::size_t>(s)]));
      v_max = std::max(v_max, std::abs(v));
      fresh[static_cast<std::size_t>(s)] = v;
    }
    value_.swap(fresh);
    if (change <= c.tolerance * v_max) {
      spdlog::info("{}: lattice DP over {} states x {} actions converged in {} sweeps", skill.name(), ns, na, sweeps_);
      return;
    }
  }
  throw std::invalid_argument(who + "value iteration did not reach the tolerance in " + std::to_string(c.max_sweeps) + " sweeps");
}

Eigen::VectorXd LatticeDp::state(std::int64_t s) const {
  const int d = static_cast<int>(nodes_.size());
  Eigen::VectorXd x(d);
  for (int k = 0; k < d; ++k) {
    x(k) = nodes_[k][static_cast<std::size_t>(s / stride_[k])];
    s %= stride_[k];
  }
  return x;
}

double LatticeDp::best(std::int64_t s, int* arg) const {
  const int d = static_cast<int>(nodes_.size());
  const int na = static_cast<int>(actions_.rows());
  int idx[16];
  std::int64_t rest = s;
  for (int k = 0; k < d; ++k) idx[k] = static_cast<int>(rest / stride_[k]), rest %= stride_[k];
  const double gamma = skill_->gamma();
  double q_best = -std::numeric_limits<double>::infinity();
  *arg = 0;
  for (int a = 0; a < na; ++a) {
    std::int64_t n = 0;
    for (int k = 0; k < d; ++k) n += stride_[k] * move_[k][static_cast<std::size_t>(idx[k]) * na + a];
    const double q = action_reward_[a] + gamma * value_[static_cast<std::size_t>(n)];
    if (q > q_best) q_best = q, *arg = a;
  }
  return state_reward_[static_cast<std::size_t>(s)] + q_best;
}

Eigen::VectorXd LatticeDp::action(std::int64_t s) const {
  int arg;
  best(s, &arg);
  return actions_.row(arg).transpose();
}

std::int64_t LatticeDp::next(std::int64_t s) const {
  int arg;
  best(s, &arg);
  const int d = static_cast<int>(nodes_.size());
  const int na = static_cast<int>(actions_.rows());
  std::int64_t rest = s, n = 0;
  for (int k = 0; k < d; ++k) {
    const int i = static_cast<int>(rest / stride_[k]);
    rest %= stride_[k];
    n += stride_[k] * move_[k][static_cast<std::size_t>(i) * na + arg];
  }
  return n;
}

}  // namespace lsp::trainer::bench
