// Policy evaluation against exact policy evaluation on the grid integrator (the dynamics land on grid
// nodes, so V^pi on the nodes is the solution of a finite linear system, found here by iteration).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tests/policy/integrator_skill.hpp"
#include "trainer/ttpi/policy_evaluation.hpp"
#include "trainer/ttpi/ttpi.hpp"

using namespace lsp;

TEST_CASE("PolicyEvaluation reaches the exact V^pi of a fixed policy, with one-step and k-step backups", "[ttpi]") {
  const double gamma = 0.9;
  const test::IntegratorSkill skill(11, gamma);
  const tt::Grid& sg = skill.state_grid();
  // A fixed policy that is not optimal: the TT policy of TTPI's first iteration.
  trainer::TtpiConfig c;
  c.iterations = 1;
  c.policy.top_k = 9;
  c.policy.refine = false;
  c.validation_starts = 0;
  c.seed = 2;
  const trainer::TtpiResult trained = trainer::train_ttpi(skill, c);

  // Exact V^pi on the nodes: successor node and reward of the policy's action at every node.
  const int n = sg.axis(0).size(), ns = n * n;
  tt::IndexBatch nodes(ns, 2);
  for (int i = 0; i < ns; ++i) nodes.row(i) << i / n, i % n;
  const tt::PointBatch x = sg.values(nodes);
  tt::PointBatch u, xn;
  trained.policy.act(x, u);
  Eigen::VectorXd r(ns);
  skill.reward(x, u, r);
  skill.step(x, u, xn);
  const tt::IndexBatch next = sg.nearest(xn);
  Eigen::VectorXd exact = Eigen::VectorXd::Zero(ns);
  for (int it = 0; it < 2000; ++it) {  // gamma^2000: far below round-off
    Eigen::VectorXd v(ns);
    for (int i = 0; i < ns; ++i) v(i) = r(i) + gamma * exact(next(i, 0) * n + next(i, 1));
    exact = v;
  }
  const double range = exact.maxCoeff() - exact.minCoeff(), v_max = exact.cwiseAbs().maxCoeff();

  for (int k : {1, 5}) {
    INFO("steps " << k);
    trainer::EvaluationSettings s;
    s.max_backups = 1000;
    s.steps = k;
    s.tolerance = 1e-9;
    s.cross.eps = 1e-12;
    s.seed = 4;
    // Held-out states = every node: the bound's max over them is the max norm the contraction needs.
    trainer::PolicyEvaluation evaluation(skill, nodes);
    trainer::EvaluationStats st;
    const tt::TensorTrain v = evaluation.run(trained.policy, nullptr, tt::TensorTrain::constant(sg.sizes(), 0.0), s, 1, st);
    CHECK(st.error_bound <= s.tolerance);
    CHECK(st.backups < s.max_backups);
    // |V - V^pi| <= the bound (tolerance x range) plus the cross error amplified by the k-step
    // contraction, eps max|V| / (1 - gamma^k), plus round-off of the sums.
    const double tol = s.tolerance * range + s.cross.eps * v_max / (1.0 - std::pow(gamma, k)) + 1e-12 * v_max;
    const Eigen::VectorXd got = v.eval(nodes);
    for (int i = 0; i < ns; ++i) CHECK(got(i) == Approx(exact(i)).margin(tol));
    CHECK(st.bellman_residual <= 2.0 * tol / range);
  }
}

TEST_CASE("PolicyEvaluation refuses bad settings with the field and range", "[ttpi]") {
  const test::IntegratorSkill skill(5, 0.9);
  trainer::TtpiConfig c;
  c.iterations = 1;
  c.validation_starts = 0;
  const trainer::TtpiResult trained = trainer::train_ttpi(skill, c);
  tt::IndexBatch held = tt::IndexBatch::Zero(3, 2);
  trainer::PolicyEvaluation evaluation(skill, held);
  trainer::EvaluationStats st;
  trainer::EvaluationSettings s;
  s.steps = 0;
  CHECK_THROWS_WITH(evaluation.run(trained.policy, nullptr, trained.value, s, 1, st), Catch::Contains("EvaluationSettings.steps"));
  s.steps = 1;
  s.tolerance = 1.0;
  CHECK_THROWS_WITH(evaluation.run(trained.policy, nullptr, trained.value, s, 1, st), Catch::Contains("EvaluationSettings.tolerance"));
  CHECK_THROWS_WITH(trainer::PolicyEvaluation(skill, tt::IndexBatch(0, 2)), Catch::Contains("held-out states"));
}
