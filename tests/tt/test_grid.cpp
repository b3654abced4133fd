#include <catch2/catch.hpp>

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
