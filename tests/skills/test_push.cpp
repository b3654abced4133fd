// Pusher-slider mechanics: closed forms, motion cone, separation, face switching, rectangular limit surface.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "common/skills/push.hpp"

using lsp::skills::ContactMode;
using lsp::kPi;
using lsp::skills::PushSkill;
using lsp::tt::PointBatch;

namespace {

// The identities below are algebraic consequences of the model, evaluated with O(10) flops on values of
// magnitude <= 1: they hold to a few ulps, so 1e-12 absolute (~4500 ulps of 1) leaves ample margin
// without hiding any modelling error (those are >= 1e-6 here).
constexpr double kTol = 1e-12;

PointBatch row(std::initializer_list<double> v) {
  PointBatch b(1, static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (double x : v) b(0, k++) = x;
  return b;
}

}  // namespace

TEST_CASE("centred sticking push is a pure translation at v_n along the push direction", "[skills][push]") {
  const PushSkill s;
  for (int f = 0; f < 4; ++f) {
    for (double th : {0.0, 0.7, -2.5}) {
      const double vn = 0.08;
      const PointBatch x = row({0.1, -0.2, th, 0.0, 0.0, double(f)});
      const PointBatch u = row({vn, 0.0, double(f)});
      REQUIRE(s.mode(x.row(0), u.row(0)) == ContactMode::sticking);
      PointBatch xn;
      s.step(x, u, xn);
      // Closed form: Q (v_n, 0) = (v_n, 0) when p_y = 0 (D = c^2 + p_x^2), omega = 0; the push direction
      // of face f is the slider x axis rotated by f pi/2, then by theta into the world.
      const double phi = th + f * kPi / 2;
      CHECK(xn(0, 0) == Approx(0.1 + vn * s.dt() * std::cos(phi)).margin(kTol));
      CHECK(xn(0, 1) == Approx(-0.2 + vn * s.dt() * std::sin(phi)).margin(kTol));
      CHECK(xn(0, 2) == Approx(th).margin(kTol));
      CHECK(xn(0, 4) == Approx(0.0).margin(kTol));
      CHECK(xn(0, 5) == f);
    }
  }
  const auto m = lsp::skills::pusher_slider_motion(s.c(), s.mu_p(), s.contact_p_x(0), 0.0, 0.05, 0.0);
  CHECK(m.v.x() == Approx(0.05).margin(kTol));
  CHECK(m.v.y() == Approx(0.0).margin(kTol));
  CHECK(m.omega == Approx(0.0).margin(kTol));
}

TEST_CASE("contact mechanics: the force passes through the contact and respects the friction cone", "[skills][push]") {
  // Independent check of every mode: with the ellipsoidal limit surface the slider twist is parallel to
  // (f_x, f_y, m / c^2), so the contact force is F ~ (v_x, v_y, c^2 omega). It must (1) act at the
  // contact point, m = p_x f_y - p_y f_x, (2) lie inside the friction cone when sticking and on its
  // edge f_y = +-mu f_x when sliding (that edge is the motion-cone boundary in velocity space), and
  // (3) the slider's contact point must move with the pusher along the normal and, up to the slip
  // pdot_y, along the face.
  const PushSkill s;
  const double c = s.c(), mu = s.mu_p();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    const int f = i % 4;
    const double px = s.contact_p_x(f), py = 0.06 * U(rng);
    const double vn = 0.05 * (1.0 + U(rng)), vt = 0.1 * U(rng);
    const auto m = lsp::skills::pusher_slider_motion(c, mu, px, py, vn, vt);
    counts[static_cast<int>(m.mode)]++;
    const double fx = m.v.x(), fy = m.v.y(), mz = c * c * m.omega;
    CHECK(mz == Approx(px * fy - py * fx).margin(kTol));
    CHECK(m.v.x() - m.omega * py == Approx(vn).margin(kTol));
    CHECK(m.v.y() + m.omega * px + m.pdot_y == Approx(vt).margin(kTol));
    const double gt = lsp::skills::motion_cone_top(c, mu, px, py), gb = lsp::skills::motion_cone_bottom(c, mu, px, py);
    switch (m.mode) {
      case ContactMode::sticking:
        CHECK(std::abs(fy) <= mu * fx + kTol);
        CHECK(m.pdot_y == 0.0);
        break;
      case ContactMode::sliding_up:
        CHECK(fy == Approx(mu * fx).margin(kTol));
        CHECK(m.pdot_y == Approx(vt - gt * vn).margin(kTol));
        CHECK(m.pdot_y > 0);
        break;
      case ContactMode::sliding_down:
        CHECK(fy == Approx(-mu * fx).margin(kTol));
        CHECK(m.pdot_y == Approx(vt - gb * vn).margin(kTol));
        CHECK(m.pdot_y < 0);
        break;
      case ContactMode::separated:
        FAIL("pusher_slider_motion never separates");
    }
  }
  // The sample must exercise all three contact modes for the test to mean anything.
  CHECK(counts[1] > 100);
  CHECK(counts[2] > 100);
  CHECK(counts[3] > 100);
}

TEST_CASE("sliding through step moves p_y by the slip and the slider as on the cone edge", "[skills][push]") {
  const PushSkill s;
  const double py = 0.02, vn = 0.05;
  const double gt = lsp::skills::motion_cone_top(s.c(), s.mu_p(), s.contact_p_x(0), py);
  const double vt = gt * vn + 0.03;  // beyond the top edge: sliding up
  const PointBatch x = row({0.0, 0.0, 0.0, 0.0, py, 0.0});
  REQUIRE(s.mode(x.row(0), row({vn, vt, 0.0}).row(0)) == ContactMode::sliding_up);
  PointBatch a, b;
  s.step(x, row({vn, vt, 0.0}), a);
  s.step(x, row({vn, gt * vn, 0.0}), b);  // the edge itself sticks
  for (int k = 0; k < 3; ++k) CHECK(a(0, k) == Approx(b(0, k)).margin(kTol));
  CHECK(a(0, 4) == Approx(py + (vt - gt * vn) * s.dt()).margin(kTol));
  CHECK(b(0, 4) == Approx(py).margin(kTol));
}

TEST_CASE("separation leaves the slider still while the pusher approaches", "[skills][push]") {
  const PushSkill s;
  const PointBatch x = row({0.2, 0.1, 0.3, 0.01, -0.01, 2.0});
  const PointBatch u = row({0.1, 0.05, 2.0});
  REQUIRE(s.mode(x.row(0), u.row(0)) == ContactMode::separated);
  PointBatch xn;
  s.step(x, u, xn);
  CHECK(xn(0, 0) == 0.2);
  CHECK(xn(0, 1) == 0.1);
  CHECK(xn(0, 2) == 0.3);
  CHECK(xn(0, 3) == Approx(0.01 - 0.1 * s.dt()).margin(kTol));
  CHECK(xn(0, 4) == Approx(-0.01 + 0.05 * s.dt()).margin(kTol));
  CHECK(xn(0, 5) == 2.0);
}

TEST_CASE("a face switch pushes on the new face in the same step and costs c_f and its travel", "[skills][push]") {
  const PushSkill s;
  // In contact on face 0; the action switches to face 3. The step must be the one taken from face 3.
  const PointBatch x = row({0.2, -0.3, 1.0, 0.0, 0.05, 0.0}), x_on3 = row({0.2, -0.3, 1.0, 0.0, 0.05, 3.0});
  PointBatch stay = row({0.06, 0.02, 0.0}), sw = row({0.06, 0.02, 3.0});
  PointBatch xn, xn3;
  s.step(x, sw, xn);
  s.step(x_on3, sw, xn3);
  for (int k = 0; k < 6; ++k) CHECK(xn(0, k) == xn3(0, k));
  CHECK(xn(0, 5) == 3.0);
  // And it is face 3's quasi-static motion: the face-frame twist rotated by theta + 3 pi/2, one Euler step.
  const auto m = lsp::skills::pusher_slider_motion(s.c(), s.mu_p(), s.contact_p_x(3), 0.05, 0.06, 0.02);
  const double phi = 1.0 + 1.5 * M_PI;
  CHECK(xn(0, 0) == Approx(0.2 + s.dt() * (std::cos(phi) * m.v.x() - std::sin(phi) * m.v.y())).margin(kTol));
  CHECK(xn(0, 1) == Approx(-0.3 + s.dt() * (std::sin(phi) * m.v.x() + std::cos(phi) * m.v.y())).margin(kTol));
  CHECK(xn(0, 2) == Approx(1.0 + s.dt() * m.omega).margin(kTol));
  CHECK(m.v.norm() > 0.0);
  Eigen::VectorXd r1(1), r2(1);
  s.reward(x, stay, r1);
  s.reward(x, sw, r2);
  // Eq. 10's 0.1 c_f (c_f = 1) plus the pusher's path as Eq. 10's action term 0.01 ||u|| charges it:
  // from p_y 0.05 on face 0 out 0.015 m (clearance 0.02 less the radius), 0.03 m up to the corner,
  // 0.08 m along face 3's side to p_y 0.05 of face 3 and in again: 0.19 m at 0.25 m/s, 30.4 steps of
  // 0.025 s, each costing 0.01 x 0.25, discounted.
  const double n = 0.19 / (0.25 * s.dt());
  CHECK(s.switch_steps(0, 3, 0.05, 0.0) == Approx(n).margin(kTol));
  const double travel = 0.01 * 0.25 * (1.0 - std::pow(s.gamma(), n)) / (1.0 - s.gamma());
  CHECK(travel == Approx(0.0658).margin(1e-4));
  CHECK(r1(0) - r2(0) == Approx(0.1 + travel).margin(kTol));
  // The same wherever the slider is.
  Eigen::VectorXd r3(1), r4(1);
  s.reward(row({-0.4, 0.1, -2.0, 0.0, 0.05, 0.0}), stay, r3);
  s.reward(row({-0.4, 0.1, -2.0, 0.0, 0.05, 0.0}), sw, r4);
  CHECK(r3(0) - r4(0) == Approx(0.1 + travel).margin(kTol));
}

TEST_CASE("a face switch's travel is the shorter way round the slider", "[skills][push]") {
  // Square 0.12 m slider, clearance 0.02 m: the pusher's path round it is the square of half side
  // 0.08 m (perimeter 0.64 m), each way out or in 0.02 - 0.005 - gap.
  const PushSkill sq;
  CHECK(sq.switch_travel(1, 1, 0.03, 0.0) == 0.0);
  CHECK(sq.switch_travel(0, 1, 0.0, 0.0) == Approx(0.03 + 0.16).margin(kTol));
  CHECK(sq.switch_travel(0, 1, 0.05, 0.0) == Approx(0.03 + 0.13 + 0.03).margin(kTol));  // the corner is 0.13 m away
  CHECK(sq.switch_travel(0, 3, 0.05, 0.0) == Approx(0.03 + 0.03 + 0.13).margin(kTol));
  CHECK(sq.switch_travel(3, 0, 0.0, 0.0) == Approx(0.03 + 0.16).margin(kTol));  // across the loop's seam
  CHECK(sq.switch_travel(0, 2, 0.05, 0.0) == Approx(0.03 + 0.32).margin(kTol));  // half the way either way
  CHECK(sq.switch_travel(2, 0, -0.04, 0.01) == Approx(2 * 0.005 + 0.32).margin(kTol));
  // A 0.2 x 0.1 m slider: sides of half length 0.07 (faces 0, 2) and 0.12 m (faces 1, 3). From p_y
  // 0.09 on face 1 to face 0, p_y clipped to 0.05 there: 0.03 m to the corner, 0.12 m along face 0's
  // side; the other way 0.76 - 0.15 m.
  const PushSkill re({{"slider_length", 0.2}, {"slider_width", 0.1}});
  CHECK(re.switch_travel(1, 0, 0.09, 0.0) == Approx(0.03 + 0.15).margin(kTol));
  CHECK(re.switch_travel(0, 1, 0.0, 0.0) == Approx(0.03 + 0.07 + 0.12).margin(kTol));
  CHECK(re.switch_steps(0, 1, 0.0, 0.0) == Approx(0.22 / (0.25 * re.dt())).margin(kTol));
}

TEST_CASE("rectangular slider: limit surface c is the mean distance from the centre", "[skills][push]") {
  // Square: c = s (sqrt 2 + ln(1 + sqrt 2)) / 6 (REFERENCE.md: 0.3826 s).
  CHECK(lsp::skills::limit_surface_c(0.12, 0.12) == Approx(0.12 * (std::sqrt(2.0) + std::log(1 + std::sqrt(2.0))) / 6).epsilon(1e-14));
  CHECK(lsp::skills::limit_surface_c(0.12, 0.12) / 0.12 == Approx(0.3826).margin(5e-5));
  // Rectangle against quadrature on the quarter rectangle [0, a] x [0, b] with N x M cells. r = |p| is
  // convex, so on every cell the midpoint value is <= the cell mean <= the mean of the four corner
  // values (Jensen / the chord bound, applied in x and then in y). Hence
  //   midpoint sum <= exact <= corner (trapezoid) sum,
  // a rigorous two-sided bound; its width is O(h^2) and is itself checked to be small.
  for (auto [L, W] : {std::pair{0.12, 0.08}, std::pair{0.05, 0.2}, std::pair{0.3, 0.3}}) {
    const double a = L / 2, b = W / 2;
    const int N = 400, M = 400;
    const double hx = a / N, hy = b / M;
    double mid = 0, trap = 0;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < M; ++j) {
        const double x0 = i * hx, y0 = j * hy;
        mid += std::hypot(x0 + hx / 2, y0 + hy / 2);
        trap += 0.25 * (std::hypot(x0, y0) + std::hypot(x0 + hx, y0) + std::hypot(x0, y0 + hy) + std::hypot(x0 + hx, y0 + hy));
      }
    mid /= N * M;
    trap /= N * M;
    const double c = lsp::skills::limit_surface_c(L, W);
    CHECK(mid <= c);
    CHECK(c <= trap);
    CHECK(trap - mid < 1e-5 * c);
    const PushSkill s({{"slider_length", L}, {"slider_width", W}});
    CHECK(s.c() == c);
    CHECK(s.contact_p_x(0) == Approx(-(a + 0.005)).margin(kTol));
    CHECK(s.contact_p_x(1) == Approx(-(b + 0.005)).margin(kTol));
    CHECK(s.state_grid().axis(4).hi() == Approx(std::max(a, b)).margin(kTol));
  }
}

TEST_CASE("p_y stays on the face of a rectangular slider", "[skills][push]") {
  const PushSkill s({{"slider_length", 0.12}, {"slider_width", 0.06}});
  // Face 0 is 0.06 m wide: a switch from face 1 at p_y = 0.05 lands clipped at 0.03.
  PointBatch xn;
  s.step(row({0, 0, 0, 0, 0.05, 1.0}), row({0, 0, 0.0}), xn);
  CHECK(xn(0, 5) == 0.0);
  CHECK(xn(0, 4) == Approx(0.03).margin(kTol));
}
