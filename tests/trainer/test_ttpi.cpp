// TTPI against exact dynamic programming on the grid integrator (dynamics land on grid nodes, so the
// tabular MDP on the grid is exactly the one TTPI approximates).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tests/policy/integrator_skill.hpp"
#include "trainer/ttpi/ttpi.hpp"

using namespace lsp;

namespace {

struct Dp {
  std::vector<double> value;    // per state node, reward units (sum_t gamma^t r)
  std::vector<int> best;        // per state node: index of the greedy action (row of `actions`)
  tt::PointBatch states, actions;
};

// `backups` exact Bellman optimality backups from V = 0 (or, with rest, from max_a r(s, a) / (1 -
// gamma)) on the grid, then the greedy policy.
Dp value_iteration(const test::IntegratorSkill& s, int backups, bool rest = false) {
  const tt::Grid& sg = s.state_grid();
  const tt::Grid& ag = s.action_grid();
  const int n = sg.axis(0).size(), ns = n * n, na = 9;
  Dp dp;
  tt::IndexBatch si(ns, 2), ai(na, 2);
  for (int i = 0; i < ns; ++i) si.row(i) << i / n, i % n;
  for (int j = 0; j < na; ++j) ai.row(j) << j / 3, j % 3;
  dp.states = sg.values(si);
  dp.actions = ag.values(ai);
  // Successor node and reward of every (state, action).
  std::vector<int> next(ns * na);
  std::vector<double> rew(ns * na);
  for (int j = 0; j < na; ++j) {
    tt::PointBatch u = dp.actions.row(j).replicate(ns, 1), xn;
    Eigen::VectorXd r(ns);
    s.step(dp.states, u, xn);
    s.reward(dp.states, u, r);
    const tt::IndexBatch ni = sg.nearest(xn);
    for (int i = 0; i < ns; ++i) {
      next[i * na + j] = ni(i, 0) * n + ni(i, 1);
      rew[i * na + j] = r(i);
    }
  }
  dp.value.assign(ns, 0.0);
  if (rest)
    for (int i = 0; i < ns; ++i) dp.value[i] = *std::max_element(rew.begin() + i * na, rew.begin() + (i + 1) * na) / (1.0 - s.gamma());
  dp.best.assign(ns, 0);
  auto greedy = [&](const std::vector<double>& v, int i, int* arg) {
    double q_best = -1e300;
    for (int j = 0; j < na; ++j) {
      const double q = rew[i * na + j] + s.gamma() * v[next[i * na + j]];
      if (q > q_best) q_best = q, *arg = j;
    }
    return q_best;
  };
  for (int b = 0; b < backups; ++b) {
    std::vector<double> v(ns);
    int arg;
    for (int i = 0; i < ns; ++i) v[i] = greedy(dp.value, i, &arg);
    dp.value = v;
  }
  for (int i = 0; i < ns; ++i) greedy(dp.value, i, &dp.best[i]);
  return dp;
}

// Crosses at 1e-10 without rounding, every action in the beam, the TT argmax itself (no lookahead),
// no validation: TTPI as exact as the tests' error bounds assume.
trainer::TtpiConfig exact_config(int iterations, std::uint64_t seed) {
  trainer::TtpiConfig c;
  c.iterations = iterations;
  c.value_cross.eps = 1e-10;
  c.advantage_cross.eps = 1e-10;
  c.value_round = 0.0;
  c.advantage_round = 0.0;
  c.policy.top_k = 9;  // every action multi-index: the argmax over actions is exact
  c.policy.refine = false;
  c.validation_starts = 0;
  c.seed = seed;
  return c;
}

}  // namespace

TEST_CASE("TTPI value and policy match exact value iteration on a grid integrator", "[ttpi]") {
  const double gamma = 0.8;
  const int iterations = 30;
  const test::IntegratorSkill skill(11, gamma);

  const trainer::TtpiConfig c = exact_config(iterations, 5);
  const trainer::TtpiResult res = trainer::train_ttpi(skill, c);
  REQUIRE(res.iterations == iterations);
  REQUIRE(res.history.size() == static_cast<std::size_t>(iterations + 1));

  // With V_0 = 0, the initial policy (argmax of the reward) is greedy for V_0, and every later policy
  // is greedy for the V it was built from, so TTPI's V_N is exactly N value-iteration backups, T^N 0,
  // up to the TT error. V (rank <= 2: it is a sum of a function of x and one of y) and A (rank <= 6)
  // are far below rmax, so the cross is exact up to its stopping test: each backup adds at most
  // eps * max|f|, and errors shrink by gamma per backup, giving at most eps max|V| / (1 - gamma).
  // The greedy actions are separated by >= 0.01 |v| (the action cost), far above that error, so the
  // policies agree and no other error enters.
  const Dp n_backups = value_iteration(skill, iterations);
  const Dp converged = value_iteration(skill, 400);  // gamma^400 ~ 1e-39: V* to round-off
  const Eigen::VectorXd v_tt = res.value.eval(skill.state_grid(), n_backups.states);
  double v_max = 0.0;
  for (double v : converged.value) v_max = std::max(v_max, std::abs(v));
  const double cross_tol = 1e-10 * v_max / (1.0 - gamma) + 1e-12 * v_max;  // + round-off of the sums
  const double tail = std::pow(gamma, iterations) * v_max;                  // |T^N 0 - V*| <= gamma^N |V*|
  for (Eigen::Index i = 0; i < v_tt.size(); ++i) {
    CHECK(v_tt(i) == Approx(n_backups.value[i]).margin(cross_tol));
    CHECK(v_tt(i) == Approx(converged.value[i]).margin(tail + cross_tol));
  }

  // The TT policy at every grid state is the DP argmax (greedy for the same V_N, which here is also the
  // greedy policy of V*: gamma^N |V*| ~ 1e-3 |V*| is below the action gaps).
  tt::PointBatch u;
  res.policy.act(n_backups.states, u);
  int differ_from_converged = 0;
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    CHECK(u.row(i) == n_backups.actions.row(n_backups.best[i]));
    differ_from_converged += n_backups.best[i] != converged.best[i];
  }
  CHECK(differ_from_converged == 0);
}

TEST_CASE("TTPI from the value of resting forever is value iteration from that start, between it and V*", "[ttpi]") {
  const double gamma = 0.8;
  const int iterations = 12;
  const test::IntegratorSkill skill(11, gamma);
  trainer::TtpiConfig c = exact_config(iterations, 5);
  c.rest_start = true;
  const trainer::TtpiResult res = trainer::train_ttpi(skill, c);
  // Each iteration's policy is greedy for the V it was built from, and V_0 is the resting value, so
  // V_N = T^N V_0 up to the cross error (as in the test above, eps max|V| / (1 - gamma)). Standing
  // still (zero velocity, no action cost) is a policy, so V_0 <= V* and T^N V_0 rises monotonically
  // to V*: V_0 <= V_N <= V*, each within the cross error.
  const Dp from_rest = value_iteration(skill, iterations, true);
  const Dp rest = value_iteration(skill, 0, true);
  const Dp converged = value_iteration(skill, 400);
  const Eigen::VectorXd v_tt = res.value.eval(skill.state_grid(), from_rest.states);
  double v_max = 0.0;
  for (double v : rest.value) v_max = std::max(v_max, std::abs(v));
  const double cross_tol = 1e-10 * v_max / (1.0 - gamma) + 1e-12 * v_max;
  int strictly_above_rest = 0;
  for (Eigen::Index i = 0; i < v_tt.size(); ++i) {
    CHECK(v_tt(i) == Approx(from_rest.value[i]).margin(cross_tol));
    CHECK(v_tt(i) >= rest.value[i] - cross_tol);
    CHECK(v_tt(i) <= converged.value[i] + cross_tol);
    strictly_above_rest += v_tt(i) > rest.value[i] + 1e-6;
  }
  // Away from the goal moving pays, so value iteration improved on resting there.
  CHECK(strictly_above_rest > 0);
}

TEST_CASE("TTPI with converged policy evaluation reaches the optimal value V* of the grid integrator", "[ttpi]") {
  const double gamma = 0.9;
  const test::IntegratorSkill skill(11, gamma);
  trainer::TtpiConfig c = exact_config(8, 3);
  c.value_backups = 200;
  c.evaluation_steps = 8;
  c.evaluation_tolerance = 1e-8;
  const trainer::TtpiResult res = trainer::train_ttpi(skill, c);
  // Every iteration stopped on its bound, in far fewer backups than one-step backups would need
  // (gamma^8 = 0.43 per backup: ~30 backups from V = 0 to 1e-8, then fewer from the warm start).
  for (std::size_t i = 1; i < res.history.size(); ++i) {
    CHECK(res.history[i].value_error_bound <= c.evaluation_tolerance);
    CHECK(res.history[i].backups < c.value_backups);
  }
  // Exact policy iteration on a finite MDP ends at the optimal policy after at most as many
  // iterations as it has distinct improving policies; for this separable integrator the greedy policy
  // of V^pi_1 (pi_1 = the reward-greedy policy, which already moves straight to the goal) is optimal,
  // so V = V* within the evaluation bound (tolerance x range) plus the cross error amplified by the
  // k-step contraction, eps max|V| / (1 - gamma^k).
  const Dp converged = value_iteration(skill, 400);
  const Eigen::VectorXd v_tt = res.value.eval(skill.state_grid(), converged.states);
  double v_max = 0.0, v_min = 0.0;
  for (double v : converged.value) v_max = std::max(v_max, std::abs(v)), v_min = std::min(v_min, v);
  const double gk = std::pow(gamma, c.evaluation_steps);
  const double tol = c.evaluation_tolerance * (-v_min) + 1e-10 * v_max / (1.0 - gk) + 1e-12 * v_max;
  for (Eigen::Index i = 0; i < v_tt.size(); ++i) CHECK(v_tt(i) == Approx(converged.value[i]).margin(tol));
  // The one-step Bellman residual of a converged V is at the level of its error.
  CHECK(res.history.back().bellman_residual <= 2.0 * tol / (-v_min));
}

TEST_CASE("TTPI refuses bad configurations with the field and range", "[ttpi]") {
  const test::IntegratorSkill skill(5, 0.9);
  trainer::TtpiConfig c;
  c.iterations = 0;
  REQUIRE_THROWS_WITH(trainer::train_ttpi(skill, c), Catch::Contains("TtpiConfig.iterations: 0 is outside [1, 100000]"));
  c = {};
  c.value_cross.eps = 0.0;
  REQUIRE_THROWS_WITH(trainer::train_ttpi(skill, c), Catch::Contains("value_cross.eps"));
  c = {};
  c.advantage_cross.rmax = 0;
  REQUIRE_THROWS_WITH(trainer::train_ttpi(skill, c), Catch::Contains("TtpiConfig.advantage_cross.rmax: 0 is outside [1, "));
  c = {};
  c.evaluation_steps = 0;
  REQUIRE_THROWS_WITH(trainer::train_ttpi(skill, c), Catch::Contains("TtpiConfig.evaluation_steps: 0 is outside [1, 10000]"));
  c = {};
  c.evaluation_tolerance = 1.0;
  REQUIRE_THROWS_WITH(trainer::train_ttpi(skill, c), Catch::Contains("TtpiConfig.evaluation_tolerance: 1 is outside [0, 1)"));
}

TEST_CASE("TTPI stops when the callback says so and keeps the last completed iteration", "[ttpi]") {
  const test::IntegratorSkill skill(7, 0.9);
  trainer::TtpiConfig c;
  c.iterations = 10;
  c.validation_starts = 4;
  int calls = 0;
  const trainer::TtpiResult res = trainer::train_ttpi(skill, c, [&](const trainer::IterationStats& s, const trainer::TtpiResult& r) {
    ++calls;
    CHECK(r.iterations == s.iteration);
    // The policy of the current iteration acts from the callback (its lookahead V is set).
    const tt::PointBatch x = skill.state_grid().values(tt::IndexBatch::Zero(1, skill.state_grid().dims()));
    tt::PointBatch u;
    CHECK_NOTHROW(r.policy_function(skill)(x, u));
    CHECK(u.rows() == 1);
    return s.iteration < 2;
  });
  CHECK(calls == 3);  // iterations 0, 1, 2
  CHECK(res.iterations == 2);
  CHECK(res.stopped);
  CHECK(res.history.size() == 3);
}
