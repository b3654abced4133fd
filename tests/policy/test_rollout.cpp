// rollout(): discounted return and success of a known policy on the grid integrator, in closed form.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>

#include "common/policy/rollout.hpp"
#include "tests/policy/integrator_skill.hpp"

using namespace lsp;

TEST_CASE("rollout matches the closed-form return of a constant-velocity policy", "[policy]") {
  const test::IntegratorSkill skill(21, 0.9);  // h = 0.1, speed h / dt = 1
  const double v = skill.action_grid().axis(0).hi();
  // Policy: move x towards 0 at full speed, leave y alone.
  const policy::PolicyFunction pi = [&](const tt::PointBatch& x, tt::PointBatch& u) {
    u.setZero(x.rows(), 2);
    for (Eigen::Index p = 0; p < x.rows(); ++p) u(p, 0) = x(p, 0) > 1e-9 ? -v : x(p, 0) < -1e-9 ? v : 0.0;
  };
  tt::PointBatch starts(3, 2);
  starts << 0.5, 0.0,   // 5 steps to the goal, then stays: succeeds
      -0.3, 0.2,        // x reaches 0 but y stays at 0.2: fails
      0.0, 0.0;         // at the goal from the start
  policy::RolloutConfig cfg;
  cfg.steps = 40;
  cfg.block = 2;  // two blocks: exercises the block split
  const policy::RolloutResult r = policy::rollout(skill, pi, starts, cfg);

  // Closed form: x_t = x_0 - 0.1 t until 0; r_t = -(|x_t| + |y| + 0.01 |u_t|).
  auto expected = [&](double x0, double y) {
    double ret = 0.0, g = 1.0, x = std::abs(x0);
    for (int t = 0; t < cfg.steps; ++t) {
      const bool moving = x > 1e-9;
      ret += g * -(x + std::abs(y) + (moving ? 0.01 * v : 0.0));
      x = moving ? std::max(0.0, x - 0.1) : 0.0;
      g *= 0.9;
    }
    return ret;
  };
  // The simulator and the closed form do the same floating-point steps up to reassociation: 1e-9 is
  // far above that round-off (~1e-15 per step x 40 steps) and far below any real error (>= 1e-3).
  CHECK(r.discounted_return(0) == Approx(expected(0.5, 0.0)).margin(1e-9));
  CHECK(r.discounted_return(1) == Approx(expected(-0.3, 0.2)).margin(1e-9));
  CHECK(r.discounted_return(2) == Approx(expected(0.0, 0.0)).margin(1e-9));
  CHECK(r.success(0));
  CHECK_FALSE(r.success(1));
  CHECK(r.success(2));
  CHECK(r.reached(2));
  CHECK(r.success_rate() == Approx(2.0 / 3.0));
  CHECK(std::abs(r.final_state(0, 0)) < 1e-9);
  CHECK(r.final_state(1, 1) == Approx(0.2));

  // A row whose state a step leaves unchanged is not simulated further (its return is the geometric
  // tail): rows 0 and 1 rest after 6 and 4 steps, row 2 after its first.
  std::atomic<long> asked{0};
  const policy::PolicyFunction counted = [&](const tt::PointBatch& x, tt::PointBatch& u) {
    asked += x.rows();
    pi(x, u);
  };
  const policy::RolloutResult c = policy::rollout(skill, counted, starts, cfg);
  CHECK(c.discounted_return.isApprox(r.discounted_return));
  CHECK(asked.load() == 6 + 4 + 1);
}

TEST_CASE("rollout rejects bad input", "[policy]") {
  const test::IntegratorSkill skill(5, 0.9);
  const policy::PolicyFunction zero = [](const tt::PointBatch& x, tt::PointBatch& u) { u.setZero(x.rows(), 2); };
  policy::RolloutConfig cfg;
  cfg.steps = 0;
  REQUIRE_THROWS_WITH(policy::rollout(skill, zero, tt::PointBatch::Zero(2, 2), cfg), Catch::Contains("steps = 0"));
  REQUIRE_THROWS_WITH(policy::rollout(skill, zero, tt::PointBatch::Zero(2, 3)), Catch::Contains("3 columns"));
  const policy::PolicyFunction wrong = [](const tt::PointBatch& x, tt::PointBatch& u) { u.setZero(x.rows(), 1); };
  REQUIRE_THROWS_WITH(policy::rollout(skill, wrong, tt::PointBatch::Zero(2, 2)), Catch::Contains("action batch"));
}
