// TT-cross: exact recovery of low-rank functions with the right ranks, tolerance on smooth functions,
// determinism, warm start, evaluation counting, option validation and edge cases.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/tt/cross.hpp"

namespace {

using lsp::tt::BatchFunction;
using lsp::tt::CrossOptions;
using lsp::tt::CrossResult;
using lsp::tt::IndexBatch;
using lsp::tt::TensorTrain;

// Node value of index i on n uniform nodes of [-1, 1].
double node(int i, int n) { return -1.0 + 2.0 * i / (n - 1); }

// A black box from a function of the node values, counting the points it is asked for.
template <class F>
BatchFunction on_nodes(int n, F f, std::atomic<long>* count = nullptr) {
  return [=](const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> v) {
    if (count) *count += idx.rows();
    std::vector<double> x(idx.cols());
    for (Eigen::Index p = 0; p < idx.rows(); ++p) {
      for (Eigen::Index k = 0; k < idx.cols(); ++k) x[k] = node(idx(p, k), n);
      v(p) = f(x);
    }
  };
}

// Max |tt - f| / max |f| on random grid points (own seed, independent of the cross's held-out points).
template <class F>
double relative_error(const TensorTrain& tt, int n, F f, int points = 5000, std::uint64_t seed = 99) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  IndexBatch idx(points, tt.dims());
  for (Eigen::Index p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < tt.dims(); ++k) idx(p, k) = pick(rng);
  Eigen::VectorXd exact(points);
  on_nodes(n, f)(idx, exact);
  const double scale = exact.cwiseAbs().maxCoeff();
  return (tt.eval(idx) - exact).cwiseAbs().maxCoeff() / (scale > 0 ? scale : 1.0);
}

// Exact low-rank functions: interpolation is exact in exact arithmetic, so the error is rounding only.
// Each core is formed with one LU solve of an r x r pivot matrix whose prrLU pivots keep its condition
// number O(1) for these smooth, well-separated factors; the product of d cores then loses a few ulp per
// core: d * r * 1e-15 is far below the 1e-11 bound used here, which still fails for any wrong rank.
constexpr double kExactTol = 1e-11;

}  // namespace

TEST_CASE("cross recovers a separable product with rank 1", "[cross]") {
  const int d = 8, n = 12;
  auto f = [](const std::vector<double>& x) {
    double v = 1.0;
    for (std::size_t k = 0; k < x.size(); ++k) v *= 1.5 + std::cos(x[k] + 0.3 * k);
    return v;
  };
  const CrossResult r = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f));
  CHECK(r.stats.converged);
  CHECK(r.tt.max_rank() == 1);
  CHECK(relative_error(r.tt, n, f) < kExactTol);
}

TEST_CASE("cross recovers sin of a sum with rank 2", "[cross]") {
  const int d = 10, n = 20;
  auto f = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return std::sin(s);
  };
  const CrossResult r = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f));
  CHECK(r.stats.converged);
  const std::vector<int> ranks = r.tt.ranks();
  for (int k = 1; k < d; ++k) CHECK(ranks[k] == 2);
  CHECK(relative_error(r.tt, n, f) < kExactTol);
}

TEST_CASE("cross recovers a sum of three separable terms with rank 3", "[cross]") {
  const int d = 7, n = 15;
  // exp(a_j sum x) for three distinct a_j: each term is rank 1 and the three are independent.
  auto f = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return std::exp(0.3 * s) + 0.5 * std::exp(-0.2 * s) - 0.7 * std::exp(0.05 * s);
  };
  const CrossResult r = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f));
  CHECK(r.stats.converged);
  const std::vector<int> ranks = r.tt.ranks();
  for (int k = 1; k < d; ++k) CHECK(ranks[k] == 3);
  CHECK(relative_error(r.tt, n, f) < kExactTol);
}

TEST_CASE("cross grows the rank to a full-rank tensor and recovers it", "[cross]") {
  // Random Gaussian 10^4 tensor: unfolding ranks are min(10^k, 10^(4-k)) = 10, 100, 10 almost surely.
  std::vector<double> table(10000);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (double& t : table) t = normal(rng);
  const BatchFunction f = [&](const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> v) {
    for (Eigen::Index p = 0; p < idx.rows(); ++p) v(p) = table[idx(p, 0) + 10 * (idx(p, 1) + 10 * (idx(p, 2) + 10 * idx(p, 3)))];
  };
  const CrossResult r = lsp::tt::cross({10, 10, 10, 10}, f);
  REQUIRE(r.stats.converged);
  CHECK(r.tt.ranks() == std::vector<int>{1, 10, 100, 10, 1});
  // Full-rank interpolation is exact; the 100 x 100 pivot solve of a Gaussian matrix has condition number
  // of order 10^2..10^3 (Edelman), so the rounding error stays below 1e3 * 100 * 1e-16 = 1e-11.
  const std::vector<double> full = r.tt.full();  // C order: last index fastest
  double err = 0, scale = 0;
  for (int i0 = 0; i0 < 10; ++i0)
    for (int i1 = 0; i1 < 10; ++i1)
      for (int i2 = 0; i2 < 10; ++i2)
        for (int i3 = 0; i3 < 10; ++i3) {
          const double exact = table[i0 + 10 * (i1 + 10 * (i2 + 10 * i3))];
          err = std::max(err, std::abs(full[((i0 * 10 + i1) * 10 + i2) * 10 + i3] - exact));
          scale = std::max(scale, std::abs(exact));
        }
  CHECK(err / scale < 1e-11);
}

TEST_CASE("cross meets the tolerance on smooth functions", "[cross]") {
  const int d = 6, n = 25;
  auto inverse_quadratic = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v * v;
    return 1.0 / (1.0 + s);
  };
  auto exp_norm = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v * v;
    return std::exp(-std::sqrt(s));
  };
  for (double eps : {1e-4, 1e-7}) {
    CrossOptions o;
    o.eps = eps;
    const CrossResult a = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, inverse_quadratic), o);
    const CrossResult b = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, exp_norm), o);
    REQUIRE(a.stats.converged);
    REQUIRE(b.stats.converged);
    CHECK(a.stats.error_estimate < eps);
    CHECK(b.stats.error_estimate < eps);
    // The stop is certified on 1000 held-out points; a fresh sample of 5000 sees a somewhat larger
    // maximum of the error's tail. 10 eps bounds that with room, yet a TT of one rank too few misses it
    // by orders of magnitude (the singular values of these functions decay by ~10x per rank).
    CHECK(relative_error(a.tt, n, inverse_quadratic) < 10 * eps);
    CHECK(relative_error(b.tt, n, exp_norm) < 10 * eps);
  }
}

TEST_CASE("cross is deterministic for a seed", "[cross]") {
  const int d = 6, n = 20;
  auto f = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v * v;
    return std::exp(-std::sqrt(s));
  };
  CrossOptions o;
  o.seed = 42;
  o.parallel_black_box = true;
  o.min_parallel_batch = 64;  // several threads really run: the result must not depend on them
  const CrossResult a = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f), o);
  const CrossResult b = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f), o);
  REQUIRE(a.tt.ranks() == b.tt.ranks());
  for (int k = 0; k < d; ++k) CHECK(a.tt.core(k) == b.tt.core(k));  // bit-exact
  CHECK(a.stats.evaluations == b.stats.evaluations);
  o.seed = 43;
  const CrossResult c = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f), o);
  CHECK(c.stats.evaluations != a.stats.evaluations);  // the seed matters (held-out points, kicks)
}

TEST_CASE("cross warm-started from a similar function needs fewer evaluations", "[cross]") {
  const int d = 8, n = 30;
  auto make = [](double a) {
    return [a](const std::vector<double>& x) {
      double s = 0;
      for (double v : x) s += v * v;
      return 1.0 / (a + s);
    };
  };
  const CrossResult first = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, make(1.0)));
  const CrossResult cold = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, make(1.1)));
  const CrossResult warm = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, make(1.1)), {}, &first.pivots);
  REQUIRE(cold.stats.converged);
  REQUIRE(warm.stats.converged);
  CHECK(warm.stats.evaluations < cold.stats.evaluations);
  CHECK(relative_error(warm.tt, n, make(1.1)) < 1e-5);  // eps 1e-6, 10x as in the smooth-function test
}

TEST_CASE("cross counts every evaluation of the black box", "[cross]") {
  const int d = 7, n = 16;
  std::atomic<long> count{0};
  auto f = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return std::cos(s) + 0.1 * x[0] * x[1];
  };
  for (bool parallel : {false, true}) {
    count = 0;
    CrossOptions o;
    o.parallel_black_box = parallel;
    o.min_parallel_batch = 64;
    const CrossResult r = lsp::tt::cross(std::vector<int>(d, n), on_nodes(n, f, &count), o);
    CHECK(r.stats.evaluations == count.load());
    CHECK(r.stats.evaluations > o.test_points);  // held-out points are counted too
  }
}

TEST_CASE("cross handles small and degenerate cases", "[cross]") {
  auto sum = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return s;
  };
  SECTION("d = 1 is exact") {
    const CrossResult r = lsp::tt::cross({9}, on_nodes(9, [](const std::vector<double>& x) { return std::exp(x[0]); }));
    REQUIRE(r.tt.dims() == 1);
    for (int i = 0; i < 9; ++i) CHECK(r.tt.at({i}) == std::exp(node(i, 9)));
    CHECK(r.stats.evaluations == 9);
  }
  SECTION("d = 2 recovers a rank-2 matrix") {
    const CrossResult r = lsp::tt::cross({20, 30}, [](const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> v) {
      for (Eigen::Index p = 0; p < idx.rows(); ++p) v(p) = idx(p, 0) * 1.0 + idx(p, 1) * idx(p, 1);
    });
    CHECK(r.tt.max_rank() == 2);
    for (int i = 0; i < 20; i += 3)
      for (int j = 0; j < 30; j += 7) CHECK(r.tt.at({i, j}) == Approx(i + 1.0 * j * j).epsilon(kExactTol).margin(kExactTol));
  }
  SECTION("n = 2 in every dimension") {
    const CrossResult r = lsp::tt::cross(std::vector<int>(6, 2), on_nodes(2, sum));
    CHECK(r.tt.max_rank() == 2);
    CHECK(relative_error(r.tt, 2, sum, 64) < kExactTol);
  }
  SECTION("a constant gives rank 1") {
    const CrossResult r = lsp::tt::cross(std::vector<int>(5, 10), on_nodes(10, [](const std::vector<double>&) { return 3.25; }));
    CHECK(r.stats.converged);
    CHECK(r.tt.max_rank() == 1);
    CHECK(r.tt.at({1, 2, 3, 4, 5}) == Approx(3.25).epsilon(1e-14));
  }
  SECTION("the zero function gives the zero TT") {
    const CrossResult r = lsp::tt::cross(std::vector<int>(5, 10), on_nodes(10, [](const std::vector<double>&) { return 0.0; }));
    CHECK(r.stats.converged);
    CHECK(r.tt.max_rank() == 1);
    CHECK(r.tt.norm() == 0.0);
    CHECK(r.stats.error_estimate == 0.0);
  }
  SECTION("rmax = 1 caps the rank") {
    CrossOptions o;
    o.rmax = 1;
    o.max_sweeps = 4;
    const CrossResult r = lsp::tt::cross(std::vector<int>(5, 10), on_nodes(10, sum), o);
    CHECK(r.tt.max_rank() == 1);
    CHECK_FALSE(r.stats.converged);  // a rank-2 function cannot meet 1e-6 at rank 1
    CHECK(r.stats.sweeps == 4);
  }
}

TEST_CASE("cross rejects bad input with a message naming it", "[cross]") {
  const BatchFunction f = on_nodes(5, [](const std::vector<double>&) { return 1.0; });
  CrossOptions o;
  o.eps = 0;
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 5}, f, o), Catch::Contains("CrossOptions.eps: 0 is outside (0, inf)"));
  o = CrossOptions{};
  o.rmax = 0;
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 5}, f, o), Catch::Contains("CrossOptions.rmax"));
  o = CrossOptions{};
  o.test_points = 3;
  o.initial_rank = 3;
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 5}, f, o), Catch::Contains("CrossOptions.test_points = 3") && Catch::Contains("> initial_rank = 3"));
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 0}, f), Catch::Contains("sizes[1] = 0"));
  lsp::tt::CrossPivots bad;
  bad.right = {IndexBatch::Constant(1, 1, 7)};
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 5}, f, {}, &bad), Catch::Contains("warm_start.right[0]") && Catch::Contains("[0, 5)"));
  const BatchFunction nan = [](const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> v) {
    if (idx.rows() > 0) v.setConstant(std::numeric_limits<double>::quiet_NaN());
  };
  REQUIRE_THROWS_WITH(lsp::tt::cross({5, 5}, nan), Catch::Contains("black box returned nan"));
}
