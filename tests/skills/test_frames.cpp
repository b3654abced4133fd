// Gamma (long-horizon start, goal -> skill state) and Phi (skill state, goal -> long-horizon DOFs).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "common/skills/frames.hpp"
#include "common/skills/skill.hpp"

using lsp::kPi;
using lsp::skills::wrap_angle;
using lsp::tt::PointBatch;

namespace {

// Each map is a rotation by a matrix built from cos/sin plus a translation, on values of magnitude
// <= ~10 (angles up to 3 pi): round-off is a few ulps of 10, ~1e-14; 1e-11 leaves margin for the
// rotation-matrix products and atan2 of the SE(3) case while any real mismatch is O(1e-3) or larger.
constexpr double kFrameTol = 1e-11;

PointBatch random_batch(std::mt19937_64& rng, int n, const std::vector<std::pair<double, double>>& box) {
  PointBatch b(n, static_cast<Eigen::Index>(box.size()));
  for (int p = 0; p < n; ++p)
    for (std::size_t k = 0; k < box.size(); ++k) b(p, k) = std::uniform_real_distribution<double>(box[k].first, box[k].second)(rng);
  return b;
}

double angle_gap(double a, double b) { return std::abs(wrap_angle(a - b)); }

}  // namespace

TEST_CASE("wrap_angle maps to (-pi, pi]", "[skills][frames]") {
  CHECK(wrap_angle(kPi) == Approx(kPi));
  CHECK(wrap_angle(-kPi) == Approx(kPi));
  CHECK(wrap_angle(3 * kPi + 0.1) == Approx(-kPi + 0.1));
  CHECK(wrap_angle(-0.2) == Approx(-0.2));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const double a = std::uniform_real_distribution<double>(-50, 50)(rng);
    const double w = wrap_angle(a);
    CHECK(w > -kPi);
    CHECK(w <= kPi);
    CHECK(std::abs(std::remainder(a - w, 2 * kPi)) < kFrameTol);
  }
}

TEST_CASE("SE(2) Gamma/Phi round-trip for push and pull, including angle wrap", "[skills][frames]") {
  std::mt19937_64 rng(11);
  const std::vector<std::pair<double, double>> world = {{-2, 2}, {-2, 2}, {-3 * kPi, 3 * kPi}};
  const PointBatch s = random_batch(rng, 500, world), g = random_batch(rng, 500, world);
  for (const char* name : {"push", "pull"}) {
    const PointBatch x = lsp::skills::skill_gamma(name, s, g);
    const PointBatch back = lsp::skills::skill_phi(name, x, g);
    for (int p = 0; p < s.rows(); ++p) {
      CHECK(back(p, 0) == Approx(s(p, 0)).margin(kFrameTol));
      CHECK(back(p, 1) == Approx(s(p, 1)).margin(kFrameTol));
      CHECK(angle_gap(back(p, 2), s(p, 2)) < kFrameTol);
      CHECK(x(p, 2) > -kPi);
      CHECK(x(p, 2) <= kPi);
      // Rigid motion: the distance to the goal is preserved.
      CHECK(std::hypot(x(p, 0), x(p, 1)) == Approx(std::hypot(s(p, 0) - g(p, 0), s(p, 1) - g(p, 1))).margin(kFrameTol));
    }
    // And the other way: skill states in the box come back from Phi then Gamma.
    const PointBatch xs = random_batch(rng, 200, {{-0.5, 0.5}, {-0.5, 0.5}, {-kPi, kPi}});
    PointBatch xs6 = xs;
    if (std::string(name) == "push") {
      xs6.conservativeResize(xs.rows(), 6);
      xs6.rightCols(3).setZero();
    }
    const PointBatch gg = random_batch(rng, 200, world);
    const PointBatch again = lsp::skills::skill_gamma(name, lsp::skills::skill_phi(name, xs6, gg), gg);
    for (int p = 0; p < xs.rows(); ++p)
      for (int k = 0; k < 3; ++k) CHECK((k < 2 ? std::abs(again(p, k) - xs(p, k)) : angle_gap(again(p, k), xs(p, k))) < kFrameTol);
  }
}

TEST_CASE("SE(2) Gamma expresses the start in the goal frame", "[skills][frames]") {
  // Goal facing world +y at (1, 0); a start 0.3 m further along world +y, facing the same way, is
  // 0.3 m ahead on the goal's own x axis with zero relative heading.
  PointBatch s(1, 3), g(1, 3);
  s << 1.0, 0.3, kPi / 2;
  g << 1.0, 0.0, kPi / 2;
  const PointBatch x = lsp::skills::gamma_push(s, g, {0.004, -0.01, 2});
  CHECK(x(0, 0) == Approx(0.3).margin(kFrameTol));
  CHECK(x(0, 1) == Approx(0.0).margin(kFrameTol));
  CHECK(x(0, 2) == Approx(0.0).margin(kFrameTol));
  CHECK(x(0, 3) == 0.004);
  CHECK(x(0, 4) == -0.01);
  CHECK(x(0, 5) == 2);
  // Start == goal maps to the skill origin.
  const PointBatch z = lsp::skills::gamma_pull(g, g);
  CHECK(z.norm() < kFrameTol);
  CHECK_THROWS_WITH(lsp::skills::gamma_push(s, g, {0, 0, 4}), Catch::Contains("face"));
}

TEST_CASE("SE(3) Gamma/Phi round-trip for pick and place", "[skills][frames]") {
  std::mt19937_64 rng(5);
  const std::vector<std::pair<double, double>> world = {{-1, 1}, {-1, 1}, {-1, 1}, {-kPi, kPi}, {-kPi, kPi}, {-kPi, kPi}};
  const PointBatch s = random_batch(rng, 300, world);
  const PointBatch g = random_batch(rng, 1, world);  // one goal for every start (broadcast)
  for (const char* name : {"pick", "place"}) {
    const PointBatch x = lsp::skills::skill_gamma(name, s, g);
    const PointBatch back = lsp::skills::skill_phi(name, x, g);
    for (int p = 0; p < s.rows(); ++p) {
      for (int k = 0; k < 3; ++k) CHECK(back(p, k) == Approx(s(p, k)).margin(kFrameTol));
      // Euler triples are not unique (pitch beyond pi/2 has a twin), so compare the rotations.
      const Eigen::Matrix3d R0 = lsp::skills::rotation_rpy(s(p, 3), s(p, 4), s(p, 5));
      const Eigen::Matrix3d R1 = lsp::skills::rotation_rpy(back(p, 3), back(p, 4), back(p, 5));
      CHECK((R0 - R1).norm() < kFrameTol);
      CHECK(std::abs(x(p, 4)) <= kPi / 2 + kFrameTol);
      CHECK(x.row(p).head<3>().norm() == Approx((s.row(p).head<3>() - g.row(0).head<3>()).norm()).margin(kFrameTol));
    }
  }
  // Canonical triples (|pitch| < pi/2) come back exactly as they were.
  const PointBatch c = random_batch(rng, 200, {{-1, 1}, {-1, 1}, {-1, 1}, {-kPi, kPi}, {-1.5, 1.5}, {-kPi, kPi}});
  const PointBatch cg = random_batch(rng, 200, world);
  const PointBatch again = lsp::skills::gamma_pick(lsp::skills::phi_pick(c, cg), cg);
  for (int p = 0; p < c.rows(); ++p)
    for (int k = 0; k < 6; ++k) CHECK((k < 3 ? std::abs(again(p, k) - c(p, k)) : angle_gap(again(p, k), c(p, k))) < kFrameTol);
  // Gimbal lock: the rotation is still recovered.
  const Eigen::Matrix3d L = lsp::skills::rotation_rpy(0.4, kPi / 2, -0.3);
  const Eigen::Vector3d rpy = lsp::skills::rpy_of(L);
  CHECK((lsp::skills::rotation_rpy(rpy(0), rpy(1), rpy(2)) - L).norm() < kFrameTol);
}

TEST_CASE("pivot Gamma concatenates start and goal angles; Phi returns beta", "[skills][frames]") {
  PointBatch s(3, 1), g(3, 1);
  s << 0.1, 0.7, 1.5;
  g << 1.2, 0.0, 0.3;
  const PointBatch x = lsp::skills::skill_gamma("pivot", s, g);
  REQUIRE(x.cols() == 2);
  CHECK((x.col(0) - s.col(0)).norm() == 0.0);
  CHECK((x.col(1) - g.col(0)).norm() == 0.0);
  CHECK((lsp::skills::skill_phi("pivot", x, g) - s).norm() == 0.0);
  CHECK(lsp::skills::long_horizon_dims("pivot") == 1);
  CHECK_THROWS_WITH(lsp::skills::skill_gamma("fly", s, g), Catch::Contains("unknown skill 'fly'") && Catch::Contains("push, pivot, pull, pick, place"));
  CHECK_THROWS_WITH(lsp::skills::gamma_pivot(s, PointBatch::Zero(2, 1)), Catch::Contains("rows"));
}

TEST_CASE("push dynamics are equivariant: the world motion does not depend on the goal frame", "[skills][frames]") {
  // The justification for Gamma = relative pose: stepping the skill in two different goal frames and
  // mapping back with Phi gives the same world slider motion (pusher actions live in the face frame).
  const auto s = lsp::skills::make_skill("push");
  std::mt19937_64 rng(17);
  const PointBatch world = random_batch(rng, 100, {{-0.2, 0.2}, {-0.2, 0.2}, {-kPi, kPi}});
  const PointBatch g1 = random_batch(rng, 100, {{-0.1, 0.1}, {-0.1, 0.1}, {-kPi, kPi}});
  const PointBatch g2 = random_batch(rng, 100, {{-0.1, 0.1}, {-0.1, 0.1}, {-kPi, kPi}});
  PointBatch u = random_batch(rng, 100, {{0.0, 0.1}, {-0.1, 0.1}, {0, 0}});
  for (int i = 0; i < 5; ++i) {
    const lsp::skills::PushContact contact{0.0, 0.01 * i, i % 4};
    for (int p = 0; p < u.rows(); ++p) u(p, 2) = contact.face;
    PointBatch x1 = lsp::skills::gamma_push(world, g1, contact), x2 = lsp::skills::gamma_push(world, g2, contact);
    s->step(x1, u, x1);
    s->step(x2, u, x2);
    const PointBatch w1 = lsp::skills::phi_push(x1, g1), w2 = lsp::skills::phi_push(x2, g2);
    for (int p = 0; p < w1.rows(); ++p) {
      CHECK(w1(p, 0) == Approx(w2(p, 0)).margin(kFrameTol));
      CHECK(w1(p, 1) == Approx(w2(p, 1)).margin(kFrameTol));
      CHECK(angle_gap(w1(p, 2), w2(p, 2)) < kFrameTol);
      CHECK(x1(p, 4) == Approx(x2(p, 4)).margin(kFrameTol));
    }
  }
}

TEST_CASE("heading_on_rest is a box's planar yaw on the face it lies on, also on a side face", "[skills][frames]") {
  using namespace lsp::skills;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-kPi, kPi), small(-1e-3, 1e-3);
  for (const auto& rest : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.0, -kPi / 2}, {kPi / 2, 0.0}, {0.0, kPi / 2}}) {
    for (int i = 0; i < 50; ++i) {
      const double theta = angle(rng);
      // A tilt of at most 1e-3 rad about a random axis, as a resting box shows in the simulator.
      const Eigen::Matrix3d tilt = rotation_rpy(small(rng), small(rng), 0.0);
      const Eigen::Matrix3d R = rotation_rpy(0.0, 0.0, theta) * tilt * rotation_rpy(rest.first, rest.second, 0.0);
      Pose6 p;
      p << 0.5, 0.0, 0.05, 0.0, 0.0, 0.0;
      p.tail<3>() = rpy_of(R);
      // The tilt moves the heading by at most its own size (second order in the tilt angle, 1e-6).
      CHECK(std::abs(wrap_angle(heading_on_rest(p, rest.first, rest.second) - theta)) <= 1e-5);
    }
  }
}
