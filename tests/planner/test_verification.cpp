// Plan verification by rollouts: a PM plan executed by proportional velocity policies in the real
// pull / pick / place simulators is confirmed; a late push disturbance breaks it.

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "planner/core/verification.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;

namespace {

// u = -gain x per coordinate (angles wrapped), clipped by the simulator to its velocity box: the
// velocity skills integrate x += dt u, so the error decays like exp(-gain t) once off the bounds.
lsp::policy::PolicyFunction proportional(double gain) {
  return [gain](const lsp::tt::PointBatch& x, lsp::tt::PointBatch& u) {
    u.resize(x.rows(), x.cols());
    for (Eigen::Index p = 0; p < x.rows(); ++p)
      for (Eigen::Index c = 0; c < x.cols(); ++c) u(p, c) = -gain * (c >= (x.cols() == 3 ? 2 : 3) ? lsp::skills::wrap_angle(x(p, c)) : x(p, c));
  };
}

}  // namespace

TEST_CASE("a PM plan verifies under proportional policies, a late push breaks it", "[verification]") {
  const auto lib = test::synthetic_library();
  const PlanningDomain d = load_planning_domain(test::domains_dir() + "/pm");
  std::mt19937_64 rng(4);
  PlanQuery q;
  q.initial = d.geometry.initial;
  q.target = test::random_target(d, rng);
  q.symbolic_init = d.task.init;
  q.seed = 2;
  const PlanResult r = plan(d, lib, q);
  REQUIRE_FALSE(r.solutions.empty());
  const Solution& s = r.solutions[0];

  std::map<std::string, std::unique_ptr<lsp::skills::Skill>> sims;
  ExecutorMap ex;
  for (const char* name : {"pull", "pick", "place"}) {
    sims[name] = lsp::skills::make_skill(name);
    ex[name] = {sims[name].get(), proportional(2.0)};
  }
  VerifyConfig vc;
  vc.steps = 400;
  const Verification v = verify_solution(d.geometry, s, ex, vc);
  REQUIRE(v.steps.size() == s.actions.size());
  for (const auto& st : v.steps) {
    INFO(st.action << " residual " << st.residual);
    CHECK(st.success);
    // 400 steps of dt: after leaving the velocity bound the error decays like exp(-2 t); far below 1 mm.
    CHECK(st.residual < 1e-3);
  }
  CHECK(v.verified);
  CHECK(v.final_error < d.geometry.success_error);

  // A 0.2 m push one step before the end of every segment leaves the last one 0.2 sqrt(3) m off.
  vc.disturbance_step = vc.steps - 1;
  vc.disturbance_m = 0.2;
  const Verification pushed = verify_solution(d.geometry, s, ex, vc);
  CHECK_FALSE(pushed.verified);
  CHECK(pushed.final_error > 0.3);

  // Observation noise of 2 mm: the policy still regulates (success region 3 cm / 15 degrees).
  vc.disturbance_step = -1;
  vc.observation_noise = 0.002;
  CHECK(verify_solution(d.geometry, s, ex, vc).verified);

  ex.erase("pull");
  REQUIRE_THROWS_WITH(verify_solution(d.geometry, s, ex, vc), Catch::Contains("no policy for skill 'pull'"));
}
