// The exact lattice value iteration of `lsp-bench values` against an independent DP, and its refusals.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "common/skills/skill.hpp"
#include "tests/policy/integrator_skill.hpp"
#include "trainer/bench/lattice_dp.hpp"
#include "trainer/ttpi/profiles.hpp"

using namespace lsp;

TEST_CASE("lattice DP of the grid integrator is the sum of two 1-D value iterations", "[bench]") {
  // Reward -(|x| + |y| + w (|v_x| + |v_y|)) and per-axis moves: V*(x, y) = W(x) + W(y), W the 1-D
  // optimal value with moves {-h, 0, h} (clipped to [-1, 1]).
  const double gamma = 0.9, w = 0.01;
  const int n = 11;
  const test::IntegratorSkill skill(n, gamma, w);
  trainer::bench::LatticeDpConfig c;
  c.tolerance = 1e-13;
  const trainer::bench::LatticeDp dp(skill, c);
  REQUIRE(dp.nodes().size() == 2);
  REQUIRE(dp.nodes()[0].size() == static_cast<std::size_t>(n));  // the moves' step h is the grid spacing
  REQUIRE(dp.states() == n * n);

  const double h = skill.spacing(), v = h / skill.dt();
  std::vector<double> W(n, 0.0);
  for (int it = 0; it < 2000; ++it) {  // gamma^2000: far below round-off
    std::vector<double> next(n);
    for (int i = 0; i < n; ++i) {
      double best = -1e300;
      for (int m = -1; m <= 1; ++m) {
        const int j = std::clamp(i + m, 0, n - 1);
        best = std::max(best, -(std::abs(-1.0 + i * h) + w * std::abs(m * v)) + gamma * W[j]);
      }
      next[i] = best;
    }
    W = next;
  }
  double v_max = 0.0;
  for (double x : W) v_max = std::max(v_max, 2.0 * std::abs(x));
  // Stopping after a sweep that changed nothing by more than tol * max|V| leaves at most
  // gamma tol max|V| / (1 - gamma) (a gamma-contraction), plus round-off of the sums.
  const double margin = gamma * c.tolerance * v_max / (1.0 - gamma) + 1e-12 * v_max;
  for (std::int64_t s = 0; s < dp.states(); ++s) {
    const Eigen::VectorXd x = dp.state(s);
    const int i = static_cast<int>(std::lround((x(0) + 1.0) / h)), j = static_cast<int>(std::lround((x(1) + 1.0) / h));
    CHECK(dp.value(s) == Approx(W[i] + W[j]).margin(margin));
  }
  // The greedy successor of the far corner moves diagonally towards the goal.
  const Eigen::VectorXd corner = dp.state(0), after = dp.state(dp.next(0));
  CHECK(after(0) == Approx(corner(0) + h));
  CHECK(after(1) == Approx(corner(1) + h));
}

TEST_CASE("lattice DP refuses skills it cannot solve exactly, naming the reason", "[bench]") {
  // push: the contact face is a categorical axis.
  const auto push = skills::make_skill("push");
  REQUIRE_THROWS_AS(trainer::bench::LatticeDp(*push), trainer::bench::LatticeUnavailable);
  REQUIRE_THROWS_WITH(trainer::bench::LatticeDp(*push), Catch::Contains("categorical"));
  // pick (3 velocity nodes per axis): six axes of 80-101 lattice nodes each, far beyond the bound.
  const auto pick = skills::make_skill("pick", trainer::make_profile("tiny", "pick").skill_overrides);
  trainer::bench::LatticeDpConfig c;
  c.max_states = 1000000;
  REQUIRE_THROWS_WITH(trainer::bench::LatticeDp(*pick, c), Catch::Contains("more than 1000000"));
}
