#include <catch2/catch.hpp>

#include <cmath>

#include "common/tt/grid.hpp"

using namespace lsp::tt;

TEST_CASE("continuous axis has uniform nodes with exact ends", "[tt][grid]") {
  const Axis a = Axis::continuous("x", -1.0, 1.0, 5);
  REQUIRE(a.size() == 5);
  CHECK(a.node(0) == -1.0);
  CHECK(a.node(4) == 1.0);
  CHECK(a.node(2) == Approx(0.0).margin(1e-15));
  CHECK(!a.is_categorical());
}

TEST_CASE("bracket and nearest locate points between nodes and clamp outside", "[tt][grid]") {
  const Axis a = Axis::continuous("x", 0.0, 4.0, 5);  // nodes 0,1,2,3,4
  Bracket b = a.bracket(2.25);
  CHECK(b.lo == 2);
  CHECK(b.w == Approx(0.25));
  CHECK(a.bracket(-3.0).lo == 0);
  CHECK(a.bracket(-3.0).w == 0.0);
  CHECK(a.bracket(9.0).lo == 4);
  CHECK(a.bracket(9.0).w == 0.0);
  CHECK(a.bracket(4.0).lo == 4);
  CHECK(a.nearest(2.6) == 3);
  CHECK(a.nearest(-1.0) == 0);
  CHECK(a.nearest(100.0) == 4);
}

TEST_CASE("graded axes: nodes denser at the middle, bracket by search, uniform nodes stay uniform", "[tt][grid]") {
  const double g = 3.0;
  const Axis a = Axis::graded("x", -0.5, 0.5, 21, g);
  REQUIRE(a.size() == 21);
  CHECK_FALSE(a.is_uniform());
  CHECK(a.node(0) == -0.5);
  CHECK(a.node(20) == 0.5);
  CHECK(a.node(10) == 0.0);
  // Spacing at the middle: half * sinh(g dt) / sinh(g) with dt = 2/20; at the ends it is larger.
  CHECK(a.node(11) - a.node(10) == Approx(0.5 * std::sinh(g * 0.1) / std::sinh(g)).epsilon(1e-12));
  CHECK(a.node(20) - a.node(19) > 5 * (a.node(11) - a.node(10)));
  for (int i = 0; i < 20; ++i) {
    // Every point between two nodes brackets to them with its linear weight.
    const double x = a.node(i) + 0.3 * (a.node(i + 1) - a.node(i));
    const Bracket b = a.bracket(x);
    CHECK(b.lo == i);
    CHECK(b.w == Approx(0.3).epsilon(1e-9));
    CHECK(a.nearest(x) == i);
    CHECK(a.nearest(a.node(i) + 0.7 * (a.node(i + 1) - a.node(i))) == i + 1);
  }
  CHECK(a.bracket(-2.0).lo == 0);
  CHECK(a.bracket(-2.0).w == 0.0);
  CHECK(a.bracket(2.0).lo == 20);
  CHECK(a.bracket(std::nan("")).lo == 0);
  CHECK(Axis::graded("x", -0.5, 0.5, 21, 0.0) == Axis::continuous("x", -0.5, 0.5, 21));
  CHECK(Axis::graded("x", -0.5, 0.5, 21, 0.0).is_uniform());
  // Nodes given explicitly: uniform ones give the uniform axis, others a graded one.
  const Axis u = Axis::continuous("x", 0.0, 4.0, 5);
  CHECK(Axis::continuous_nodes("x", u.nodes()).is_uniform());
  const Axis v = Axis::continuous_nodes("x", {0.0, 0.5, 2.0, 4.0});
  CHECK_FALSE(v.is_uniform());
  CHECK(v.bracket(1.25).lo == 1);
  CHECK(v.bracket(1.25).w == Approx(0.5));
  REQUIRE_THROWS_WITH(Axis::continuous_nodes("x", {0.0, 1.0, 1.0}), Catch::Contains("strictly increasing"));
  REQUIRE_THROWS_WITH(Axis::graded("x", 0.0, 1.0, 5, -1.0), Catch::Contains("grading"));
}

TEST_CASE("categorical axis maps to the nearest value with no interpolation", "[tt][grid]") {
  const Axis a = Axis::categorical("face", {0, 1, 2, 3});
  CHECK(a.is_categorical());
  CHECK(a.bracket(2.4).lo == 2);
  CHECK(a.bracket(2.4).w == 0.0);
  CHECK(a.nearest(2.6) == 3);
}

TEST_CASE("bad axes are rejected with a message naming the axis", "[tt][grid]") {
  REQUIRE_THROWS_WITH(Axis::continuous("theta", 0, 1, 1), Catch::Contains("theta") && Catch::Contains("n >= 2"));
  REQUIRE_THROWS_WITH(Axis::continuous("theta", 1, 0, 5), Catch::Contains("lo < hi"));
  REQUIRE_THROWS_WITH(Axis::categorical("f", {}), Catch::Contains("at least one"));
  REQUIRE_THROWS_WITH(Axis::categorical("f", {1, 1}), Catch::Contains("distinct"));
}

TEST_CASE("grid maps index batches to values and points to nearest nodes", "[tt][grid]") {
  const Grid g({Axis::continuous("x", 0, 1, 11), Axis::categorical("f", {-2, 5})});
  IndexBatch idx(2, 2);
  idx << 3, 1, 10, 0;
  const PointBatch v = g.values(idx);
  CHECK(v(0, 0) == Approx(0.3));
  CHECK(v(0, 1) == 5);
  CHECK(v(1, 1) == -2);
  CHECK(g.nearest(v) == idx);
  CHECK(g.slice(1, 1).axis(0).name() == "f");
  CHECK(g.concat(g).dims() == 4);
}
