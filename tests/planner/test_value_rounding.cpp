// The planner's rounded copy of V: the SVD-rounding bound ||V_r - V||_F <= rel_tol ||V||_F over the
// whole grid, ranks that do not grow, the measured change it reports, and its bad input.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "planner/core/value_rounding.hpp"
#include "planner_fixtures.hpp"

using namespace lsp;
using namespace lsp::planner;

namespace {

// A smooth synthetic V plus a small rank-6 random part: TT-cross leaves such ranks (its noise floor),
// which rounding removes.
store::Model noisy_model(const std::string& skill, double noise, std::uint64_t seed) {
  store::Model m = test::synthetic_model(skill);
  store::NamedTT& v = m.tensors.at("value");
  const std::vector<int>& sizes = v.tt.sizes();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::MatrixXd> cores;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int r0 = k == 0 ? 1 : 6, r1 = k + 1 == sizes.size() ? 1 : 6;
    Eigen::MatrixXd c(r0 * sizes[k], r1);
    for (int i = 0; i < c.size(); ++i) c.data()[i] = g(rng);
    cores.push_back(c);
  }
  tt::TensorTrain e(cores, sizes);
  e *= noise * v.tt.norm() / e.norm();
  v.tt = v.tt + e;
  return m;
}

double frobenius(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("Rounding V for planning keeps the SVD bound over the whole grid and lowers the ranks", "[value_rounding]") {
  for (const std::string skill : {"pull", "pivot"}) {
    for (const double tol : {1e-3, 1e-2}) {
      store::Model m = noisy_model(skill, 1e-4, 7);
      const tt::TensorTrain before = m.tensor("value").tt;
      const ValueRounding r = round_value(m, tol, 500, 3);
      const tt::TensorTrain& after = m.tensor("value").tt;
      INFO(skill << " rel_tol " << tol);
      CHECK(r.ranks_before == before.ranks());
      CHECK(r.ranks_after == after.ranks());
      for (std::size_t k = 0; k < r.ranks_after.size(); ++k) CHECK(r.ranks_after[k] <= r.ranks_before[k]);
      CHECK(after.max_rank() < before.max_rank());  // the rank-6 part is below the tolerance
      const std::vector<double> full_before = before.full(), full_after = after.full();
      double norm = 0.0;
      for (double x : full_before) norm += x * x;
      // The bound is exact in exact arithmetic; 1e-12 of the norm covers the floating-point sums.
      const double change = frobenius(full_before, full_after);
      CHECK(change <= tol * std::sqrt(norm) * (1.0 + 1e-12));
      CHECK(r.probes == 500);
      // Off the nodes V is a convex (multilinear) combination of node values, so the change at any
      // probe is at most the largest change at a node, itself at most the Frobenius norm of the change.
      CHECK(r.max_error_fraction > 0.0);
      CHECK(r.max_error_fraction * r.range <= change * (1.0 + 1e-12));
    }
  }
}

TEST_CASE("Rounding at 0 leaves V as stored; a tolerance outside [0, 1) is refused", "[value_rounding]") {
  store::Model m = noisy_model("pull", 1e-4, 7);
  const tt::TensorTrain before = m.tensor("value").tt;
  const ValueRounding r = round_value(m, 0.0);
  CHECK(r.ranks_after == before.ranks());
  CHECK(m.tensor("value").tt.full() == before.full());
  REQUIRE_THROWS_WITH(round_value(m, 1.0), Catch::Contains("value rounding") && Catch::Contains("1"));
  REQUIRE_THROWS_WITH(round_value(m, -0.1), Catch::Contains("value rounding"));
  store::Model empty;
  empty.skill = "pull";
  REQUIRE_THROWS_WITH(round_value(empty, 1e-3), Catch::Contains("pull") && Catch::Contains("value"));
}
