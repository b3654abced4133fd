#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "common/tt/tensor_train.hpp"

using namespace lsp::tt;

namespace {

TensorTrain random_tt(const std::vector<int>& sizes, int r, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Eigen::MatrixXd> cores;
  int r0 = 1;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int r1 = (k + 1 == sizes.size()) ? 1 : r;
    Eigen::MatrixXd c(r0 * sizes[k], r1);
    for (int i = 0; i < c.size(); ++i) c.data()[i] = g(rng);
    cores.push_back(c);
    r0 = r1;
  }
  return TensorTrain(cores, sizes);
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

double max_abs(const std::vector<double>& a) {
  double m = 0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

// Round-off of a length-d chain of r x r products is O(d r eps) relative to the entries' scale.
constexpr double kRoundOff = 1e-12;

}  // namespace

TEST_CASE("constructor rejects cores that do not chain", "[tt]") {
  std::vector<Eigen::MatrixXd> cores{Eigen::MatrixXd::Ones(3, 2), Eigen::MatrixXd::Ones(5, 1)};
  REQUIRE_THROWS_WITH(TensorTrain(cores, {3, 3}), Catch::Contains("core 1"));
  REQUIRE_NOTHROW(TensorTrain({Eigen::MatrixXd::Ones(3, 2), Eigen::MatrixXd::Ones(6, 1)}, {3, 3}));
  REQUIRE_THROWS_WITH(TensorTrain({Eigen::MatrixXd::Ones(3, 2)}, {3}), Catch::Contains("last core"));
}

TEST_CASE("batched evaluation agrees with single entries and with the full tensor", "[tt]") {
  const TensorTrain t = random_tt({4, 3, 5, 2}, 3, 1);
  const std::vector<double> f = t.full();
  IndexBatch idx(4 * 3 * 5 * 2, 4);
  int p = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 5; ++c)
        for (int d = 0; d < 2; ++d) idx.row(p++) << a, b, c, d;
  const Eigen::VectorXd v = t.eval(idx);
  for (int q = 0; q < idx.rows(); ++q) CHECK(v(q) == Approx(f[q]).margin(kRoundOff * max_abs(f)));
  IndexBatch bad(1, 4);
  bad << 0, 0, 5, 0;
  REQUIRE_THROWS_WITH(t.eval(bad), Catch::Contains("dimension 2"));
}

TEST_CASE("rank-one and constant tensors", "[tt]") {
  Eigen::VectorXd a(2), b(3);
  a << 2, -1;
  b << 1, 3, 5;
  const TensorTrain t = TensorTrain::rank_one({a, b});
  CHECK(t.at({1, 2}) == Approx(-5));
  CHECK(t.sum() == Approx((2 - 1) * 9.0));
  const TensorTrain c = TensorTrain::constant({3, 4, 2}, 0.5);
  CHECK(c.sum() == Approx(0.5 * 24));
  CHECK(c.max_rank() == 1);
}

TEST_CASE("sum, dot and norm match the full tensor", "[tt]") {
  const TensorTrain a = random_tt({3, 4, 3, 2}, 3, 2), b = random_tt({3, 4, 3, 2}, 2, 3);
  const auto fa = a.full(), fb = b.full();
  double s = 0, d = 0, n = 0;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    s += fa[i];
    d += fa[i] * fb[i];
    n += fa[i] * fa[i];
  }
  const double scale = max_abs(fa) * max_abs(fb) * fa.size();
  CHECK(a.sum() == Approx(s).margin(kRoundOff * max_abs(fa) * fa.size()));
  CHECK(a.dot(b) == Approx(d).margin(kRoundOff * scale));
  CHECK(a.norm() == Approx(std::sqrt(n)).epsilon(1e-12));
}

TEST_CASE("addition and scaling are exact; ranks add", "[tt]") {
  const TensorTrain a = random_tt({3, 2, 4}, 2, 4), b = random_tt({3, 2, 4}, 3, 5);
  const TensorTrain c = a + 2.0 * b;
  CHECK(c.ranks() == std::vector<int>{1, 5, 5, 1});
  const auto fa = a.full(), fb = b.full(), fc = c.full();
  std::vector<double> expect(fa.size());
  for (std::size_t i = 0; i < fa.size(); ++i) expect[i] = fa[i] + 2 * fb[i];
  CHECK(max_abs_diff(fc, expect) <= kRoundOff * max_abs(expect));
  const TensorTrain z = a - a;
  CHECK(max_abs(z.full()) <= kRoundOff * max_abs(fa));
  const TensorTrain one_d = TensorTrain::rank_one({Eigen::VectorXd::Ones(3)}) + TensorTrain::rank_one({Eigen::VectorXd::Ones(3)});
  CHECK(one_d.at({1}) == 2.0);
}

TEST_CASE("orthogonalisation keeps the tensor and makes cores orthonormal", "[tt]") {
  const TensorTrain t = random_tt({4, 3, 5, 3}, 3, 6);
  const auto f = t.full();
  TensorTrain l = t;
  l.orthogonalize_left();
  CHECK(max_abs_diff(l.full(), f) <= kRoundOff * max_abs(f));
  for (int k = 0; k + 1 < l.dims(); ++k) {
    const Eigen::MatrixXd g = l.core(k).transpose() * l.core(k);
    CHECK((g - Eigen::MatrixXd::Identity(g.rows(), g.cols())).norm() < 1e-12);
  }
  TensorTrain r = t;
  r.orthogonalize_right();
  CHECK(max_abs_diff(r.full(), f) <= kRoundOff * max_abs(f));
  for (int k = 1; k < r.dims(); ++k) {
    // Right-orthonormal: sum_i S_i S_i^T = I.
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(r.rank(k), r.rank(k));
    for (int i = 0; i < r.size(k); ++i) g += r.slice(k, i) * r.slice(k, i).transpose();
    CHECK((g - Eigen::MatrixXd::Identity(g.rows(), g.cols())).norm() < 1e-12);
  }
}

TEST_CASE("rounding recovers the true rank and respects its error bound", "[tt]") {
  const TensorTrain a = random_tt({5, 4, 6, 5}, 3, 7);
  TensorTrain twice = a + a;  // rank 6 representation of a rank-3 tensor
  twice.round(1e-10);
  CHECK(twice.max_rank() == 3);
  const auto fa = a.full(), ft = twice.full();
  std::vector<double> expect(fa.size());
  for (std::size_t i = 0; i < fa.size(); ++i) expect[i] = 2 * fa[i];
  CHECK(max_abs_diff(ft, expect) <= 1e-9 * max_abs(expect));

  // Truncation with a loose tolerance: the Frobenius error is at most tol * ||T||.
  const TensorTrain b = random_tt({6, 6, 6, 6}, 5, 8);
  for (double tol : {0.3, 0.1, 0.01}) {
    TensorTrain r = b;
    r.round(tol);
    CHECK(r.max_rank() <= 5);
    CHECK((r - b).norm() <= tol * b.norm() * (1 + 1e-10));
  }
  TensorTrain capped = b;
  capped.round(0.0, 2);
  CHECK(capped.max_rank() == 2);
}

TEST_CASE("interpolation is exact for multilinear functions and categorical nodes", "[tt]") {
  // f(x, y, c) = (1 + 2x)(3 - y) c + (x - 1)(2 y) : multilinear in x and y, any function of categorical c.
  const Grid g({Axis::continuous("x", -1, 1, 7), Axis::continuous("y", 0, 2, 5), Axis::categorical("c", {1, 4, 9})});
  auto factor = [](const Axis& ax, auto fn) {
    Eigen::VectorXd v(ax.size());
    for (int i = 0; i < ax.size(); ++i) v(i) = fn(ax.node(i));
    return v;
  };
  const TensorTrain t = TensorTrain::rank_one({factor(g.axis(0), [](double x) { return 1 + 2 * x; }), factor(g.axis(1), [](double y) { return 3 - y; }),
                                               factor(g.axis(2), [](double c) { return c; })}) +
                        TensorTrain::rank_one({factor(g.axis(0), [](double x) { return x - 1; }), factor(g.axis(1), [](double y) { return 2 * y; }),
                                               Eigen::VectorXd::Ones(3)});
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ux(-1, 1), uy(0, 2);
  PointBatch x(200, 3);
  for (int p = 0; p < 200; ++p) x.row(p) << ux(rng), uy(rng), (p % 3 == 0 ? 1.2 : p % 3 == 1 ? 4.0 : 8.0);
  const Eigen::VectorXd v = t.eval(g, x);
  for (int p = 0; p < 200; ++p) {
    const double c = g.axis(2).node(g.axis(2).nearest(x(p, 2)));
    const double expect = (1 + 2 * x(p, 0)) * (3 - x(p, 1)) * c + (x(p, 0) - 1) * 2 * x(p, 1);
    CHECK(v(p) == Approx(expect).margin(1e-12 * 50));
  }
  // Outside the box the value is clamped to the boundary.
  PointBatch out(1, 3), edge(1, 3);
  out << 3.0, -1.0, 1;
  edge << 1.0, 0.0, 1;
  CHECK(t.eval(g, out)(0) == Approx(t.eval(g, edge)(0)));
}

TEST_CASE("points sharing leading coordinates evaluate exactly as they do alone, in any batch order", "[tt]") {
  // Many points share their first one, two or three coordinates (a lookahead's candidates, a cross's
  // fibres), batches are larger than one parallel chunk, and one coordinate is NaN (clamped to the
  // axis's first node): each value must be the one the point gets evaluated on its own, bit for bit.
  const Grid g({Axis::continuous("a", -1, 1, 9), Axis::continuous("b", 0, 2, 7), Axis::continuous("c", -3, 3, 11),
                Axis::categorical("f", {0, 1, 2, 3})});
  const TensorTrain t = random_tt(g.sizes(), 5, 4);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ua(-1.2, 1.2), ub(-0.1, 2.1), uc(-3.5, 3.5);
  std::uniform_int_distribution<int> uf(0, 3), share(0, 3);
  PointBatch x(1500, 4);
  for (int p = 0; p < x.rows(); ++p) {
    x.row(p) << ua(rng), ub(rng), uc(rng), uf(rng);
    const int m = share(rng);
    if (p > 0) x.row(p).head(m) = x.row(p - 1).head(m);  // copy a prefix of the previous point
  }
  x(700, 1) = std::nan("");
  const Eigen::VectorXd v = t.eval(g, x);
  for (int p = 0; p < x.rows(); ++p) {
    const Eigen::VectorXd alone = t.eval(g, x.row(p));
    CHECK(v(p) == alone(0));
  }
}
