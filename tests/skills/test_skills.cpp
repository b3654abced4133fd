// The Skill interface over all five skills: factory, parameters round trip, overrides, reward, step, success.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "common/skills/pivot.hpp"
#include "common/skills/skill.hpp"

using lsp::kPi;
using lsp::skills::make_skill;
using lsp::skills::Skill;
using lsp::tt::PointBatch;
using nlohmann::json;

namespace {

bool is_angle(const Skill& s, int k) {
  const auto& a = s.state_grid().axis(k);
  return !a.is_categorical() && a.lo() == -kPi && a.hi() == kPi;
}

// Uniform points in a grid's box (categorical axes: a random value); `widen` > 1 samples beyond the box.
PointBatch sample(const lsp::tt::Grid& g, std::mt19937_64& rng, int n, double widen = 1.0) {
  PointBatch b(n, g.dims());
  for (int k = 0; k < g.dims(); ++k) {
    const auto& a = g.axis(k);
    for (int p = 0; p < n; ++p) {
      if (a.is_categorical()) {
        b(p, k) = a.node(std::uniform_int_distribution<int>(0, a.size() - 1)(rng));
      } else {
        const double mid = 0.5 * (a.lo() + a.hi()), half = 0.5 * (a.hi() - a.lo()) * widen;
        b(p, k) = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
      }
    }
  }
  return b;
}

// The state at "error" e from the skill's target (e has one entry per regulated coordinate) and the
// zero action (pushing: on the current face).
struct Target {
  int n_err;
  std::function<PointBatch(const Eigen::VectorXd&)> state;
  PointBatch zero_action;
};

Target target_of(const Skill& s) {
  const std::string& n = s.name();
  if (n == "push") {
    PointBatch u = PointBatch::Zero(1, 3);
    u(0, 2) = 2;
    return {3, [](const Eigen::VectorXd& e) {
              PointBatch x(1, 6);
              x << e(0), e(1), e(2), 0.01, 0.02, 2;
              return x;
            },
            u};
  }
  if (n == "pivot") {
    return {1, [](const Eigen::VectorXd& e) {
              PointBatch x(1, 2);
              x << 0.5 + e(0), 0.5;
              return x;
            },
            PointBatch::Zero(1, 1)};
  }
  const int d = s.state_grid().dims();
  return {d, [d](const Eigen::VectorXd& e) { return PointBatch(e.transpose().head(d)); }, PointBatch::Zero(1, d)};
}

double reward1(const Skill& s, const PointBatch& x, const PointBatch& u) {
  Eigen::VectorXd r(1);
  s.reward(x, u, r);
  return r(0);
}

}  // namespace

TEST_CASE("every skill name resolves, with its own name and consistent grids", "[skills]") {
  REQUIRE(lsp::skills::skill_names() == std::vector<std::string>{"push", "pivot", "pull", "pick", "place"});
  const std::vector<int> state_dims = {6, 2, 3, 6, 6}, action_dims = {3, 1, 3, 6, 6};
  for (std::size_t i = 0; i < 5; ++i) {
    const std::string name = lsp::skills::skill_names()[i];
    const auto s = make_skill(name);
    CHECK(s->name() == name);
    CHECK(s->state_grid().dims() == state_dims[i]);
    CHECK(s->action_grid().dims() == action_dims[i]);
    CHECK(s->gamma() == 0.99);
    CHECK(s->dt() > 0);
  }
  const auto push = make_skill("push");
  CHECK(push->state_grid().axis(5).is_categorical());
  CHECK(push->action_grid().axis(2).nodes() == std::vector<double>{0, 1, 2, 3});
  CHECK_THROWS_WITH(make_skill("walk"), Catch::Contains("unknown skill 'walk'") && Catch::Contains("push, pivot, pull, pick, place"));
}

TEST_CASE("make_skill(name, s.parameters()) rebuilds an identical skill", "[skills]") {
  std::mt19937_64 rng(2024);
  const json tweaks = {{"dt", 0.05}, {"state_grid", {{"x", {{"nodes", 31}, {"lo", -0.4}, {"grading", 2.0}}}}}};
  for (const auto& name : lsp::skills::skill_names()) {
    json o = name == "pivot" ? json{{"dt", 0.05}, {"state_grid", {{"beta", {{"nodes", 31}}}}}} : tweaks;
    if (name == "push") o["slider_width"] = 0.08;
    const auto a = make_skill(name, o);
    const json pa = a->parameters();
    for (const json& p : {pa, json::parse(pa.dump())}) {  // in memory and through text (the model file)
      const auto b = make_skill(name, p);
      CHECK(b->parameters() == pa);
      CHECK(b->state_grid() == a->state_grid());
      CHECK(b->action_grid() == a->action_grid());
      CHECK(b->dt() == a->dt());
      const PointBatch x = sample(a->state_grid(), rng, 64), u = sample(a->action_grid(), rng, 64);
      PointBatch xa, xb;
      a->step(x, u, xa);
      b->step(x, u, xb);
      CHECK(xa == xb);
      Eigen::VectorXd ra(64), rb(64);
      a->reward(x, u, ra);
      b->reward(x, u, rb);
      CHECK(ra == rb);
    }
    // Every entry documents its unit and source.
    for (auto it = pa.begin(); it != pa.end(); ++it) {
      if (it.key() == "skill") continue;
      if (it->is_array()) {
        for (const auto& ax : *it) {
          CHECK(ax.contains("unit"));
          CHECK(!ax["source"].get<std::string>().empty());
        }
      } else {
        CHECK(it->contains("unit"));
        CHECK(!(*it)["source"].get<std::string>().empty());
      }
    }
  }
}

TEST_CASE("overrides set grid resolutions and physical constants", "[skills]") {
  const auto s = make_skill("push", {{"slider_length", 0.1}, {"state_grid", json::array({{{"name", "y"}, {"nodes", 9}}})}, {"action_grid", {{"v_t", {{"nodes", 5}, {"lo", -0.05}, {"hi", 0.05}}}}}});
  CHECK(s->state_grid().axis(1).size() == 9);
  CHECK(s->action_grid().axis(1).size() == 5);
  CHECK(s->action_grid().axis(1).lo() == -0.05);
  CHECK(s->parameters()["slider_length"]["value"] == 0.1);
  const auto p = make_skill("pick", {{"state_grid", {{"theta", {{"nodes", 7}}}}}, {"gamma", 0.95}});
  CHECK(p->state_grid().axis(5).size() == 7);
  CHECK(p->gamma() == 0.95);
  // Graded nodes: denser at the middle of the box, the same ends.
  const auto g = make_skill("push", {{"state_grid", {{"theta", {{"nodes", 21}, {"grading", 2.0}}}}}});
  const lsp::tt::Axis& th = g->state_grid().axis(2);
  CHECK_FALSE(th.is_uniform());
  CHECK(th.lo() == s->state_grid().axis(2).lo());
  CHECK(th.node(11) - th.node(10) < th.node(20) - th.node(19));
}

TEST_CASE("bad overrides name the field, the value and the allowed range", "[skills]") {
  using Catch::Contains;
  CHECK_THROWS_WITH(make_skill("push", {{"slider_length", -0.1}}), Contains("slider_length") && Contains("-0.1") && Contains("(0, 2]"));
  CHECK_THROWS_WITH(make_skill("pull", {{"state_grid", {{"x", {{"nodes", 1}}}}}}), Contains("state_grid.x.nodes") && Contains("[2, 100000]"));
  CHECK_THROWS_WITH(make_skill("pull", {{"state_grid", {{"x", {{"nodes", 2.5}}}}}}), Contains("state_grid.x.nodes") && Contains("2.5"));
  CHECK_THROWS_WITH(make_skill("pull", {{"state_grid", {{"x", {{"lo", 0.6}}}}}}), Contains("state_grid.x") && Contains("lo < hi"));
  CHECK_THROWS_WITH(make_skill("push", {{"state_grid", {{"theta", {{"lo", -1}}}}}}), Contains("state_grid.theta.lo") && Contains("cannot change"));
  CHECK_THROWS_WITH(make_skill("push", {{"action_grid", {{"v_n", {{"lo", -0.1}}}}}}), Contains("action_grid.v_n.lo") && Contains(">= 0"));
  CHECK_THROWS_WITH(make_skill("push", {{"bogus", 1}}), Contains("unknown field 'bogus'") && Contains("slider_length"));
  CHECK_THROWS_WITH(make_skill("pivot", {{"gamma", 1.0}}), Contains("'gamma'") && Contains("(0, 1)"));
  CHECK_THROWS_WITH(make_skill("pivot", {{"dt", "fast"}}), Contains("'dt'") && Contains("must be a number"));
  CHECK_THROWS_WITH(make_skill("pivot", {{"dt", std::numeric_limits<double>::quiet_NaN()}}), Contains("'dt'") && Contains("finite"));
  CHECK_THROWS_WITH(make_skill("pivot", {{"state_grid", {{"q", {{"nodes", 3}}}}}}), Contains("unknown axis 'q'") && Contains("beta, beta_goal"));
  CHECK_THROWS_WITH(make_skill("push", {{"state_grid", {{"f_c", {{"nodes", 3}}}}}}), Contains("state_grid.f_c.nodes") && Contains("categorical"));
  CHECK_THROWS_WITH(make_skill("push", {{"skill", "pull"}}), Contains("'skill'") && Contains("push"));
  CHECK_THROWS_WITH(make_skill("push", {{"pusher_radius", {{"value", 0.01}, {"unit", "mm"}}}}), Contains("pusher_radius.unit") && Contains("\"m\""));
  CHECK_THROWS_WITH(make_skill("push", {{"action_grid", {{"f_n", {{"values", {"a", "b"}}}}}}}), Contains("action_grid.f_n.values") && Contains("[0.0,1.0,2.0,3.0]"));
  CHECK_THROWS_WITH(make_skill("push", {{"state_grid", {{"gap", {{"hi", 0.05}}}}}}), Contains("state_grid.gap.hi") && Contains("0.035"));
  CHECK_THROWS_WITH(make_skill("push", {{"state_grid", {{"x", {{"grading", -1}}}}}}), Contains("state_grid.x.grading") && Contains("[0, 20]"));
  CHECK_THROWS_WITH(make_skill("push", {{"state_grid", {{"f_c", {{"grading", 2}}}}}}), Contains("state_grid.f_c.grading") && Contains("categorical"));
  CHECK(make_skill("push", {{"gap_max", 0.05}})->state_grid().axis(3).hi() == 0.05);
  CHECK_THROWS_WITH(make_skill("pull", json::array({1, 2})), Contains("pull") && Contains("JSON object"));
}

TEST_CASE("reward is 0 only at the target with zero action and decreases with the error", "[skills]") {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> N(0.0, 1.0);
  for (const auto& name : lsp::skills::skill_names()) {
    const auto s = make_skill(name);
    const Target t = target_of(*s);
    CHECK(reward1(*s, t.state(Eigen::VectorXd::Zero(6)), t.zero_action) == 0.0);
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(6);
      for (int k = 0; k < t.n_err; ++k) d(k) = N(rng);
      // Largest step keeping every coordinate in its box (pivot: beta in [0, pi/2] around 0.5).
      const double reach = name == "pivot" ? 0.5 : 0.45;
      d *= reach / d.head(t.n_err).cwiseAbs().maxCoeff();
      double prev = 0.0;
      for (int i = 1; i <= 20; ++i) {
        const double r = reward1(*s, t.state(d * (i / 20.0)), t.zero_action);
        CHECK(r < prev);  // strictly: every term is a norm growing linearly along the ray
        prev = r;
      }
      // A non-zero action alone also costs.
      const PointBatch u = sample(s->action_grid(), rng, 1);
      PointBatch uu = u;
      if (name == "push") uu(0, 2) = t.zero_action(0, 2);
      if (uu.leftCols(name == "push" ? 2 : uu.cols()).norm() > 0) CHECK(reward1(*s, t.state(Eigen::VectorXd::Zero(6)), uu) < 0.0);
    }
    // The orientation cost uses the wrapped difference: a full turn costs nothing.
    for (int k = 0; k < s->state_grid().dims(); ++k) {
      if (!is_angle(*s, k)) continue;
      Eigen::VectorXd e = Eigen::VectorXd::Zero(6);
      e(k) = 0.3;
      const double r0 = reward1(*s, t.state(e), t.zero_action);
      e(k) = 0.3 - 2 * kPi;
      CHECK(reward1(*s, t.state(e), t.zero_action) == Approx(r0).margin(1e-12));
      e(k) = kPi - 0.1;  // close to -pi + 0.1 ... 0.1 from pi: error is pi - 0.1, not more
      const double r1 = reward1(*s, t.state(e), t.zero_action);
      e(k) = -kPi + 0.1;
      CHECK(reward1(*s, t.state(e), t.zero_action) == Approx(r1).margin(1e-12));
    }
  }
}

TEST_CASE("step is deterministic, may alias its input and stays in the state box", "[skills]") {
  std::mt19937_64 rng(1);
  for (const auto& name : lsp::skills::skill_names()) {
    const auto s = make_skill(name);
    const auto& g = s->state_grid();
    // States in the box, actions up to twice beyond their box (the skill clips them).
    const PointBatch x = sample(g, rng, 500), u = sample(s->action_grid(), rng, 500, 2.0);
    PointBatch a, b;
    s->step(x, u, a);
    s->step(x, u, b);
    CHECK(a == b);
    PointBatch c = x;
    s->step(c, u, c);
    CHECK(c == a);
    for (int p = 0; p < a.rows(); ++p)
      for (int k = 0; k < g.dims(); ++k) {
        const auto& ax = g.axis(k);
        if (ax.is_categorical()) {
          CHECK(std::find(ax.nodes().begin(), ax.nodes().end(), a(p, k)) != ax.nodes().end());
        } else {
          CHECK(a(p, k) >= ax.lo());
          CHECK(a(p, k) <= ax.hi());
          if (is_angle(*s, k)) CHECK(a(p, k) > -kPi);
        }
      }
    // Many steps from the box never leave it either (clipping at the walls).
    PointBatch y = x;
    for (int i = 0; i < 200; ++i) s->step(y, u, y);
    for (int k = 0; k < g.dims(); ++k) {
      CHECK(y.col(k).minCoeff() >= g.axis(k).lo());
      CHECK(y.col(k).maxCoeff() <= g.axis(k).hi());
    }
    CHECK_THROWS_WITH(s->step(x.leftCols(1), u, a), Catch::Contains(name) && Catch::Contains("columns"));
    CHECK_THROWS_WITH(s->step(x.topRows(3), u, a), Catch::Contains("rows"));
    Eigen::VectorXd r(3);
    CHECK_THROWS_WITH(s->reward(x, u, r), Catch::Contains("entries"));
  }
}

TEST_CASE("velocity skills integrate the commanded velocity", "[skills]") {
  const auto s = make_skill("pull");
  PointBatch x(1, 3), u(1, 3), xn;
  x << 0.1, -0.2, 3.0;
  u << 0.05, -0.1, 0.5;
  s->step(x, u, xn);
  CHECK(xn(0, 0) == Approx(0.1 + 0.05 * s->dt()).margin(1e-15));
  CHECK(xn(0, 1) == Approx(-0.2 - 0.1 * s->dt()).margin(1e-15));
  CHECK(xn(0, 2) == Approx(lsp::skills::wrap_angle(3.0 + 0.5 * s->dt())).margin(1e-15));
  const auto v = make_skill("pivot");
  PointBatch b(2, 2), w(2, 1), bn;
  b << 1.5, 0.2, 0.01, 0.2;
  w << 0.5, -0.5;
  v->step(b, w, bn);
  CHECK(bn(0, 0) == Approx(std::min(kPi / 2, 1.5 + 0.5 * v->dt())));
  CHECK(bn(1, 0) == 0.0);
  CHECK(bn(0, 1) == 0.2);
}

TEST_CASE("success: position error < 0.03 m and orientation error < 15 degrees", "[skills]") {
  const double deg = kPi / 180;
  for (const auto& name : lsp::skills::skill_names()) {
    const auto s = make_skill(name);
    const Target t = target_of(*s);
    auto ok = [&](const Eigen::VectorXd& e) {
      lsp::skills::BoolArray b(1);
      s->success(t.state(e), b);
      return b(0);
    };
    Eigen::VectorXd e = Eigen::VectorXd::Zero(6);
    CHECK(ok(e));
    if (name == "pivot") {
      e(0) = 14 * deg;
      CHECK(ok(e));
      e(0) = -16 * deg;
      CHECK(!ok(e));
      continue;
    }
    e(0) = 0.029;
    CHECK(ok(e));
    e(0) = 0.031;
    CHECK(!ok(e));
    e(0) = 0.02;
    e(1) = 0.025;  // |(0.02, 0.025)| = 0.032: Euclidean, not per axis
    CHECK(!ok(e));
    e.setZero();
    const int k = name == "push" || name == "pull" ? 2 : 5;
    e(k) = 14 * deg;
    CHECK(ok(e));
    e(k) = 16 * deg;
    CHECK(!ok(e));
    e(k) = 2 * kPi - 14 * deg;  // wrapped
    CHECK(ok(e));
  }
}

TEST_CASE("pivot box centre: the box touches the wall and the floor without entering them", "[skills][pivot]") {
  // A box of half-sides (l1, l2) rotated by beta has half-extents l1 cos b + l2 sin b (x) and
  // l1 sin b + l2 cos b (y); placing the centre there puts its lowest corner on the floor and its
  // wall-side corner on the wall. Check it on the corners themselves (either rotation sense).
  const auto s = make_skill("pivot");
  const auto& pv = dynamic_cast<const lsp::skills::PivotSkill&>(*s);
  const double l1 = pv.half_length(), l2 = pv.half_height();
  Eigen::VectorXd betas = Eigen::VectorXd::LinSpaced(31, 0.0, kPi / 2);
  const auto centres = lsp::skills::pivot_box_centre(betas, l1, l2);
  for (int i = 0; i < betas.size(); ++i) {
    const double c = std::cos(betas(i)), sn = std::sin(betas(i));
    double min_x = 1e9, min_y = 1e9;
    for (double a : {-l1, l1})
      for (double b : {-l2, l2}) {
        min_x = std::min(min_x, centres(i, 0) + c * a - sn * b);
        min_y = std::min(min_y, centres(i, 1) + sn * a + c * b);
      }
    CHECK(min_x == Approx(0.0).margin(1e-15));
    CHECK(min_y == Approx(0.0).margin(1e-15));
  }
  CHECK(lsp::skills::pivot_box_centre(0.0, l1, l2).isApprox(Eigen::Vector2d(l1, l2)));
  CHECK(lsp::skills::pivot_box_centre(kPi / 2, l1, l2).isApprox(Eigen::Vector2d(l2, l1)));
}
