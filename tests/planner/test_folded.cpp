// FoldedTt against TensorTrain::eval: batches with constant columns (prefix, middle, suffix, all), a
// few-valued last varying column (merged per value), values outside the box (clamped), and the cache
// across calls whose constants change.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "planner/core/folded_tt.hpp"

using namespace lsp;

namespace {

tt::TensorTrain random_tt(const std::vector<int>& sizes, const std::vector<int>& ranks, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::MatrixXd> cores;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    Eigen::MatrixXd c(ranks[k] * sizes[k], ranks[k + 1]);
    for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = g(rng);
    cores.push_back(c);
  }
  return tt::TensorTrain(cores, sizes);
}

// |folded - eval| <= tol * sum of |products|: both sum the same r0 r1 ... products in different orders;
// each partial sum of at most d * rmax^2 terms loses a few eps relative to the absolute sum, which is
// bounded by the product of the slices' absolute row sums; 1e-12 of a generous |value| + 1 scale
// covers d = 5, rmax = 5 (d rmax^2 eps ~ 3e-14) with two orders of margin.
void check_batch(const tt::TensorTrain& t, const tt::Grid& grid, const tt::PointBatch& x, planner::FoldedTt& f) {
  const Eigen::VectorXd ref = t.eval(grid, x);
  Eigen::VectorXd out = Eigen::VectorXd::Constant(x.rows(), 2.0);
  f.add_eval(t, grid, x, out);
  for (Eigen::Index p = 0; p < x.rows(); ++p) REQUIRE(out(p) - 2.0 == Approx(ref(p)).margin(1e-12 * (std::abs(ref(p)) + 1.0)));
}

}  // namespace

TEST_CASE("FoldedTt equals TensorTrain::eval with constant and few-valued columns", "[folded]") {
  std::mt19937_64 rng(7);
  const tt::Grid grid({tt::Axis::continuous("a", -1.0, 1.0, 7), tt::Axis::continuous("b", 0.0, 2.0, 6),
                       tt::Axis::categorical("c", {0.0, 1.0, 2.0, 3.0}), tt::Axis::continuous("d", -3.0, 3.0, 8),
                       tt::Axis::continuous("e", 0.0, 1.0, 5)});
  const tt::TensorTrain t = random_tt(grid.sizes(), {1, 3, 5, 4, 5, 1}, rng);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  auto value = [&](int k) {
    const auto& ax = grid.axis(k);
    if (ax.is_categorical()) return ax.node(static_cast<int>(4 * u(rng) / 1.4 + 0.5) % 4);
    return ax.lo() + (ax.hi() - ax.lo()) * u(rng);  // some outside [lo, hi]: clamped by both
  };
  planner::FoldedTt f;
  // Masks of constant columns (bit k: column k constant), and whether the last varying column takes
  // only three values.
  for (int mask : {0, 1, 3, 4, 6, 16, 24, 17, 10, 30, 31}) {
    for (bool few : {false, true}) {
      const int n = 400;
      tt::PointBatch x(n, grid.dims());
      for (int k = 0; k < grid.dims(); ++k) {
        const double c = value(k);
        for (int p = 0; p < n; ++p) x(p, k) = (mask >> k) & 1 ? c : value(k);
      }
      int last = -1;
      for (int k = 0; k < grid.dims(); ++k)
        if (!((mask >> k) & 1)) last = k;
      if (few && last >= 0) {
        const double v[3] = {value(last), value(last), value(last)};
        for (int p = 0; p < n; ++p) x(p, last) = v[p % 3];
      }
      check_batch(t, grid, x, f);
      check_batch(t, grid, x, f);  // the cached contraction
    }
  }
}
