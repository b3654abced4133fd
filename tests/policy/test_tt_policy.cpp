// TtPolicy: the action is the argmax of the advantage over the action grid, at grid states and at
// interpolated states; a model that is not right-orthonormal is refused.
#include <catch2/catch.hpp>

#include <random>

#include "common/policy/tt_policy.hpp"
#include "integrator_skill.hpp"
#include "common/tt/optimize.hpp"

using namespace lsp;

namespace {

tt::TensorTrain random_tt(const std::vector<int>& sizes, int rank, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::MatrixXd> cores;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int rl = k == 0 ? 1 : rank, rr = k + 1 == sizes.size() ? 1 : rank;
    Eigen::MatrixXd c(rl * sizes[k], rr);
    for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = n(rng);
    cores.push_back(c);
  }
  return tt::TensorTrain(cores, sizes);
}

// Brute force: argmax over every action node of A(x, a) evaluated by interpolation on the full grid.
tt::PointBatch brute_force(const tt::TensorTrain& a, const tt::Grid& sg, const tt::Grid& ag, const tt::PointBatch& x) {
  const tt::Grid full = sg.concat(ag);
  int na = 1;
  for (int s : ag.sizes()) na *= s;
  tt::IndexBatch ai(na, ag.dims());
  for (int i = 0; i < na; ++i)
    for (int k = ag.dims() - 1, r = i; k >= 0; --k) {
      ai(i, k) = r % ag.axis(k).size();
      r /= ag.axis(k).size();
    }
  const tt::PointBatch av = ag.values(ai);
  tt::PointBatch best(x.rows(), ag.dims());
  for (Eigen::Index p = 0; p < x.rows(); ++p) {
    tt::PointBatch xu(na, full.dims());
    for (int i = 0; i < na; ++i) xu.row(i) << x.row(p), av.row(i);
    Eigen::Index j;
    a.eval(full, xu).maxCoeff(&j);
    best.row(p) = av.row(j);
  }
  return best;
}

}  // namespace

TEST_CASE("TtPolicy picks the exact argmax over the action grid when the beam holds every action", "[policy]") {
  const tt::Grid sg({tt::Axis::continuous("x", -1, 1, 5), tt::Axis::continuous("y", 0, 2, 4)});
  const tt::Grid ag({tt::Axis::categorical("face", {0, 1, 2}), tt::Axis::continuous("v", -1, 1, 4)});
  const tt::TensorTrain a = random_tt({5, 4, 3, 4}, 3, 11);
  policy::TtPolicyConfig cfg;
  cfg.top_k = 12;  // = 3 x 4 action multi-indices: the beam drops nothing, the result is exact
  const policy::TtPolicy pi = policy::TtPolicy::from_advantage(a, sg, ag, cfg);

  SECTION("at grid states") {
    tt::IndexBatch idx(20, 2);
    for (int i = 0; i < 20; ++i) idx.row(i) << i / 4, i % 4;
    const tt::PointBatch x = sg.values(idx);
    tt::PointBatch u_idx, u_x;
    pi.act(idx, u_idx);
    pi.act(x, u_x);
    const tt::PointBatch expect = brute_force(a, sg, ag, x);
    CHECK(u_idx == expect);
    CHECK(u_x == expect);
  }
  SECTION("at interpolated states") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ux(-1, 1), uy(0, 2);
    tt::PointBatch x(50, 2);
    for (int p = 0; p < 50; ++p) x.row(p) << ux(rng), uy(rng);
    tt::PointBatch u;
    pi.act(x, u);
    CHECK(u == brute_force(a, sg, ag, x));
  }
}

TEST_CASE("TtPolicy refuses bad models and inputs", "[policy]") {
  const tt::Grid sg({tt::Axis::continuous("x", -1, 1, 5)});
  const tt::Grid ag({tt::Axis::continuous("v", -1, 1, 4), tt::Axis::continuous("w", -1, 1, 3)});
  const tt::TensorTrain a = random_tt({5, 4, 3}, 2, 5);
  REQUIRE_THROWS_WITH(policy::TtPolicy(a, sg, ag), Catch::Contains("not right-orthonormal"));
  REQUIRE_THROWS_WITH(policy::TtPolicy::from_advantage(random_tt({5, 4}, 2, 1), sg, ag), Catch::Contains("dimensions"));
  policy::TtPolicyConfig bad;
  bad.top_k = 0;
  REQUIRE_THROWS_WITH(policy::TtPolicy::from_advantage(a, sg, ag, bad), Catch::Contains("top_k = 0"));
  const policy::TtPolicy pi = policy::TtPolicy::from_advantage(a, sg, ag);
  tt::PointBatch u;
  REQUIRE_THROWS_WITH(pi.act(tt::PointBatch(3, 2), u), Catch::Contains("2 columns, expected 1"));
}

TEST_CASE("the lookahead chooses the best step a constraint allows, and the best of all when it allows none", "[policy]") {
  const test::IntegratorSkill skill(5, 0.9);
  const tt::Grid& sg = skill.state_grid();
  const tt::Grid& ag = skill.action_grid();
  const tt::TensorTrain a = random_tt({5, 5, 3, 3}, 3, 21);
  const tt::TensorTrain v = random_tt({5, 5}, 2, 22);
  policy::TtPolicyConfig cfg;
  cfg.top_k = 9;  // every action: the lookahead alone decides
  const policy::TtPolicy pi = policy::TtPolicy::from_advantage(a, sg, ag, cfg);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(-0.9, 0.9);
  tt::PointBatch x(40, 2);
  for (int p = 0; p < 40; ++p) x.row(p) << ux(rng), ux(rng);

  // Brute force over the 9 actions: Q = r + gamma V(f(x, u)), best allowed first, ties to the lower index.
  const tt::PointBatch every = ag.values([] {
    tt::IndexBatch i(9, 2);
    for (int k = 0; k < 9; ++k) i.row(k) << k / 3, k % 3;
    return i;
  }());
  const auto expect = [&](const auto& allowed) {
    tt::PointBatch best(x.rows(), 2);
    for (Eigen::Index p = 0; p < x.rows(); ++p) {
      const tt::PointBatch xs = x.row(p).replicate(9, 1);
      tt::PointBatch xn;
      Eigen::VectorXd r(9);
      skill.reward(xs, every, r);
      skill.step(xs, every, xn);
      const Eigen::VectorXd q = r + skill.gamma() * v.eval(sg, xn);
      Eigen::Index j = -1;
      for (Eigen::Index c = 0; c < 9; ++c)
        if (allowed(xs.row(c), xn.row(c)) && (j < 0 || q(c) > q(j))) j = c;
      if (j < 0) q.maxCoeff(&j);
      best.row(p) = every.row(j);
    }
    return best;
  };
  using Row = Eigen::Ref<const Eigen::RowVectorXd>;
  // Moving right is not allowed.
  const auto no_right = [](const Row& s, const Row& n) { return n(0) <= s(0); };
  const auto nothing = [](const Row&, const Row&) { return false; };
  const auto all = [](const Row&, const Row&) { return true; };
  tt::PointBatch u_free, u_left, u_none;
  pi.act(x, policy::Lookahead{&skill, &v, {}}, u_free);
  pi.act(x, policy::Lookahead{&skill, &v, no_right}, u_left);
  pi.act(x, policy::Lookahead{&skill, &v, nothing}, u_none);
  CHECK(u_free == expect(all));
  CHECK(u_left == expect(no_right));
  CHECK(u_none == u_free);
  CHECK((u_left.col(0).array() <= 0.0).all());
  // The constraint binds somewhere: otherwise the check above proves nothing.
  CHECK((u_free.col(0).array() > 0.0).any());
}
