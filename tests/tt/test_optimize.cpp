// TT optimisation: conditioning, deterministic top-k beam search, prioritised sampling.
// TTs are built exactly as sums of rank-1 terms, so nothing here depends on TT-cross.

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "common/tt/optimize.hpp"

namespace {

using lsp::tt::Axis;
using lsp::tt::Grid;
using lsp::tt::IndexBatch;
using lsp::tt::PointBatch;
using lsp::tt::TensorTrain;
using Catch::Matchers::Contains;
using Terms = std::vector<std::vector<Eigen::VectorXd>>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

TensorTrain sum_of(const Terms& terms) {
  TensorTrain t = TensorTrain::rank_one(terms[0]);
  for (std::size_t j = 1; j < terms.size(); ++j) t = t + TensorTrain::rank_one(terms[j]);
  return t;
}

// The same sum with |factors|: evaluated anywhere it bounds the sum of |path products| that the
// rounding errors of any contraction order of the TT are proportional to.
TensorTrain abs_sum_of(const Terms& terms) {
  Terms a = terms;
  for (auto& term : a)
    for (auto& f : term) f = f.cwiseAbs();
  return sum_of(a);
}

Terms random_terms(const std::vector<int>& sizes, int count, double lo, double hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  Terms terms(count);
  for (auto& term : terms)
    for (int n : sizes) {
      Eigen::VectorXd f(n);
      for (int i = 0; i < n; ++i) f(i) = u(rng);
      term.push_back(f);
    }
  return terms;
}

// Gaussian bump exp(-|x - c|^2 / s2) on the grid's nodes, as a rank-1 term.
std::vector<Eigen::VectorXd> bump(const Grid& g, const std::vector<double>& c, double height, double s2) {
  std::vector<Eigen::VectorXd> f;
  for (int k = 0; k < g.dims(); ++k) {
    Eigen::VectorXd v(g.axis(k).size());
    for (int i = 0; i < v.size(); ++i) v(i) = std::exp(-std::pow(g.axis(k).node(i) - c[k], 2) / s2);
    f.push_back(v);
  }
  f[0] *= height;
  return f;
}

Grid uniform_grid(int d, int n, double lo, double hi) {
  std::vector<Axis> axes;
  for (int k = 0; k < d; ++k) axes.push_back(Axis::continuous("x" + std::to_string(k), lo, hi, n));
  return Grid(axes);
}

Grid mixed_grid() {
  return Grid({Axis::continuous("x0", -1, 1, 6), Axis::categorical("face", {0, 1, 2}), Axis::continuous("x2", 0, 2, 5), Axis::continuous("x3", -1, 1, 7),
               Axis::continuous("x4", -0.5, 0.5, 4)});
}

// Random points in the box widened by 20% on each side, so clamping is exercised too.
PointBatch random_points(const Grid& g, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  PointBatch x(n, g.dims());
  for (int k = 0; k < g.dims(); ++k) {
    const Axis& a = g.axis(k);
    const double w = 0.2 * (a.hi() - a.lo());
    std::uniform_real_distribution<double> u(a.lo() - w, a.hi() + w);
    for (int p = 0; p < n; ++p) x(p, k) = a.is_categorical() ? a.node(static_cast<int>(rng() % a.size())) : u(rng);
  }
  return x;
}

std::vector<int> flat_to_index(long flat, const std::vector<int>& sizes) {
  std::vector<int> idx(sizes.size());
  for (int k = static_cast<int>(sizes.size()) - 1; k >= 0; --k) {
    idx[k] = static_cast<int>(flat % sizes[k]);
    flat /= sizes[k];
  }
  return idx;
}

long index_to_flat(const int* idx, const std::vector<int>& sizes) {
  long flat = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) flat = flat * sizes[k] + idx[k];
  return flat;
}

std::vector<int> row(const IndexBatch& b, Eigen::Index r) { return std::vector<int>(b.row(r).data(), b.row(r).data() + b.cols()); }

// Pearson chi-square of observed counts against probabilities (cells with p = 0 must be empty).
double chi_square(const std::vector<long>& counts, const std::vector<double>& p, long n, int* cells) {
  double x2 = 0.0;
  *cells = 0;
  for (std::size_t c = 0; c < p.size(); ++c) {
    if (p[c] == 0.0) {
      REQUIRE(counts[c] == 0);
      continue;
    }
    ++*cells;
    const double e = p[c] * static_cast<double>(n);
    x2 += (counts[c] - e) * (counts[c] - e) / e;
  }
  return x2;
}

// Upper 1e-6 quantile of chi-square with k degrees of freedom (Wilson-Hilferty, z = 4.753): a
// correct sampler exceeds it with probability 1e-6; the seeds are fixed, so the test is repeatable.
double chi_square_limit(int k) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + 4.753 * std::sqrt(a), 3);
}

}  // namespace

TEST_CASE("condition agrees with direct evaluation", "[tt][optimize]") {
  const Grid g = mixed_grid();
  const Terms terms = random_terms(g.sizes(), 3, -1.0, 1.0, 11);
  const TensorTrain t = sum_of(terms), a = abs_sum_of(terms);
  const int d = g.dims(), r = 3;

  struct Case {
    std::vector<int> dims;
    std::vector<double> values;
  };
  // Between nodes, on a categorical value, outside the box (clamped), leading, trailing, interior.
  const std::vector<Case> cases = {{{1, 3}, {2.0, 0.37}}, {{3, 1}, {1.7, 1.0}}, {{0}, {-0.93}}, {{4, 2}, {0.11, -3.0}}, {{0, 1, 2, 3}, {0.2, 0.0, 1.3, -0.6}}};
  for (const Case& c : cases) {
    const lsp::tt::ConditionedTT ct = lsp::tt::condition(t, g, c.dims, c.values);
    const int f = d - static_cast<int>(c.dims.size());
    REQUIRE(ct.tt.dims() == f);
    REQUIRE(ct.grid.dims() == f);
    REQUIRE(static_cast<int>(ct.free_dims.size()) == f);
    const PointBatch xf = random_points(ct.grid, 300, 5);
    PointBatch x(xf.rows(), d);
    for (int j = 0; j < f; ++j) x.col(ct.free_dims[j]) = xf.col(j);
    for (std::size_t j = 0; j < c.dims.size(); ++j) x.col(c.dims[j]).setConstant(c.values[j]);
    const Eigen::VectorXd direct = t.eval(g, x), cond = ct.tt.eval(ct.grid, xf), bound = a.eval(g, x);
    for (int p = 0; p < x.rows(); ++p) {
      // Each side sums r products of d interpolated factors: first-order error <= (d + r + 2) eps
      // times the sum of |products|, which a(x) bounds; twice that for the two sides, x2 slack.
      INFO("point " << p);
      REQUIRE(std::abs(direct(p) - cond(p)) <= 4.0 * (d + r + 2) * kEps * bound(p));
    }
  }
}

TEST_CASE("condition rejects bad input with a message naming it", "[tt][optimize]") {
  const Grid g = mixed_grid();
  const TensorTrain t = sum_of(random_terms(g.sizes(), 2, -1.0, 1.0, 3));
  REQUIRE_THROWS_WITH(lsp::tt::condition(t, g, {5}, {0.0}), Contains("dimension 5 is outside [0, 5)"));
  REQUIRE_THROWS_WITH(lsp::tt::condition(t, g, {1, 1}, {0.0, 1.0}), Contains("fixed twice"));
  REQUIRE_THROWS_WITH(lsp::tt::condition(t, g, {0, 1, 2, 3, 4}, {0, 0, 0, 0, 0}), Contains("at least one must stay free"));
  REQUIRE_THROWS_WITH(lsp::tt::condition(t, g, {2}, {std::nan("")}), Contains("not finite"));
  REQUIRE_THROWS_WITH(lsp::tt::condition(t, uniform_grid(5, 4, 0, 1), {2}, {0.5}), Contains("grid axis 0"));
}

TEST_CASE("prefix conditioning agrees with direct evaluation", "[tt][optimize]") {
  const Grid g = mixed_grid();
  const Terms terms = random_terms(g.sizes(), 3, -1.0, 1.0, 17);
  const TensorTrain t = sum_of(terms), a = abs_sum_of(terms);
  const int d = g.dims(), r = 3;
  const PointBatch x_full = random_points(g, 257, 23);
  std::mt19937_64 rng(29);

  for (int m = 0; m <= d; ++m) {
    const PointBatch xm = x_full.leftCols(m);
    const lsp::tt::PrefixContraction pre = lsp::tt::condition_prefix(t, g, xm);
    REQUIRE(pre.dims == m);
    REQUIRE(pre.left.rows() == x_full.rows());
    REQUIRE(pre.left.cols() == t.rank(m));
    // Complete each prefix with random tail nodes and contract the tail by hand.
    PointBatch x = x_full;
    Eigen::VectorXd completed(x.rows());
    for (int p = 0; p < x.rows(); ++p) {
      Eigen::RowVectorXd v = pre.left.row(p);
      for (int k = m; k < d; ++k) {
        const int i = static_cast<int>(rng() % t.size(k));
        x(p, k) = g.axis(k).node(i);
        v = v * t.slice(k, i);
      }
      completed(p) = v(0);
    }
    const Eigen::VectorXd direct = t.eval(g, x), bound = a.eval(g, x);
    for (int p = 0; p < x.rows(); ++p) {
      INFO("m = " << m << ", point " << p);
      // Same bound as for condition: two contraction orders of r products of d factors.
      REQUIRE(std::abs(direct(p) - completed(p)) <= 4.0 * (d + r + 2) * kEps * bound(p));
    }
  }

  // Integer prefixes: the same as the continuous ones at the node values. A node value maps back to
  // its index only up to a few ulps of (n - 1), which can turn into an interpolation weight of
  // 1e-15 towards a neighbour; with O(1) factors, 3 terms and 3 dimensions that is far below 1e-13.
  IndexBatch idx(40, 3);
  for (int p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < 3; ++k) idx(p, k) = static_cast<int>(rng() % t.size(k));
  const lsp::tt::PrefixContraction by_index = lsp::tt::condition_prefix(t, idx);
  const lsp::tt::PrefixContraction by_value = lsp::tt::condition_prefix(t, g, g.slice(0, 3).values(idx));
  REQUIRE((by_index.left - by_value.left).cwiseAbs().maxCoeff() < 1e-13);
  REQUIRE_THROWS_WITH(lsp::tt::condition_prefix(t, IndexBatch::Constant(1, 2, 9)), Contains("index 9 of row 0 is outside [0, 6)"));
}

TEST_CASE("top-k finds the known unique maximiser", "[tt][optimize]") {
  SECTION("small tensor, checked against brute force") {
    // Nodes -1, -0.75, ..., 1: both centres are nodes. The second bump adds < 1e-4 at c, while
    // the nearest neighbour of c is exp(-0.0625 / 0.5) = 0.88 below it, so c is the unique maximum.
    const Grid g = uniform_grid(4, 9, -1, 1);
    const std::vector<double> c = {0.25, -0.5, 0.75, 0.0};
    const TensorTrain t = sum_of({bump(g, c, 1.0, 0.5), bump(g, {-0.75, 0.75, -0.75, 0.75}, 0.5, 0.5)});
    const std::vector<double> full = t.full();
    const long flat_max = std::max_element(full.begin(), full.end()) - full.begin();
    const std::vector<int> expected = {5, 2, 7, 4};
    REQUIRE(flat_to_index(flat_max, t.sizes()) == expected);

    for (int k : {1, 10, 50}) {
      lsp::tt::TopKConfig cfg;
      cfg.k = k;
      const lsp::tt::TopKResult res = lsp::tt::top_k(t, cfg);
      REQUIRE(res.k == k);
      REQUIRE(row(res.best, 0) == expected);
      for (int j = 0; j < res.k; ++j) {
        const std::vector<int> idx = row(res.candidates, j);
        // Values come from a right-orthogonalised copy: Householder QR is backward stable, so
        // they match the entries to a few hundred eps of the largest entry (~1).
        REQUIRE(res.values(0, j) == Approx(full[index_to_flat(idx.data(), t.sizes())]).margin(1e-13));
        if (j > 0) REQUIRE(res.values(0, j) <= res.values(0, j - 1));
      }
    }
  }

  SECTION("8-D tensor of 11^8 entries, and the same shifted to mixed signs") {
    // Nodes -1, -0.8, ..., 1. |c - c2|^2 = 5.04, so the second bump adds 0.8 exp(-10) < 4e-5 at c;
    // any other node is at least 0.04 away in squared distance, hence below exp(-0.08) + 4e-5.
    const Grid g = uniform_grid(8, 11, -1, 1);
    const std::vector<double> c = {0.2, -0.4, 0.6, 0.0, -0.8, 0.4, 1.0, -0.2};
    const std::vector<double> c2 = {-0.6, 0.6, -0.4, 0.8, 0.2, -0.6, 0.0, 0.6};
    const TensorTrain t = sum_of({bump(g, c, 1.0, 0.5), bump(g, c2, 0.8, 0.5)});
    const std::vector<int> expected = {6, 3, 8, 5, 1, 7, 10, 4};

    const lsp::tt::TopKResult res = lsp::tt::top_k(t);
    REQUIRE(row(res.best, 0) == expected);
    REQUIRE(res.best_value(0) == Approx(t.at(expected)).margin(1e-13));

    // Mixed signs: entries in about [-0.6, 0.4]. The policy recipe: shift positive, right-orthogonalise.
    const TensorTrain neg = t - TensorTrain::constant(t.sizes(), 0.6);
    const double shift = lsp::tt::positive_shift(neg);
    const TensorTrain model = lsp::tt::prepare_for_top_k(neg, shift);
    REQUIRE(lsp::tt::right_orthonormality_error(model, 1) < 1e-12);
    const lsp::tt::TopKResult pos = lsp::tt::top_k_beam(model, lsp::tt::no_prefix(1));
    REQUIRE(row(pos.best, 0) == expected);
    REQUIRE(pos.best_value(0) - shift == Approx(neg.at(expected)).margin(1e-12));
  }
}

TEST_CASE("beam top-k on a right-orthogonalised rank-1 TT is exact, for every prefix", "[tt][optimize]") {
  const std::vector<int> sizes = {5, 4, 3, 8, 6, 7};
  const Grid g = Grid({Axis::continuous("s0", 0, 1, 5), Axis::continuous("s1", -2, 2, 4), Axis::categorical("a0", {1, 2, 3}), Axis::continuous("a1", 0, 1, 8),
                       Axis::continuous("a2", 0, 1, 6), Axis::continuous("a3", 0, 1, 7)});
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Terms f = random_terms(sizes, 1, 0.1, 1.0, seed);
    TensorTrain model = TensorTrain::rank_one(f[0]);
    model.orthogonalize_right();
    // Positive factors: every slice is a_j(i) times a fixed tensor, so the norm ranking is exactly
    // the ranking of a_j(i) and even a beam of width 1 is exact.
    std::vector<int> argmax;
    double tail_max = 1.0;
    for (int k = 2; k < 6; ++k) {
      Eigen::Index i;
      tail_max *= f[0][k].maxCoeff(&i);
      argmax.push_back(static_cast<int>(i));
    }
    const PointBatch states = random_points(g.slice(0, 2), 50, seed + 100);
    const lsp::tt::PrefixContraction pre = lsp::tt::condition_prefix(model, g, states);
    for (int k : {1, 3}) {
      lsp::tt::TopKConfig cfg;
      cfg.k = k;
      const lsp::tt::TopKResult res = lsp::tt::top_k_beam(model, pre, cfg);
      REQUIRE(res.best.rows() == 50);
      REQUIRE(res.candidates.rows() == 50 * k);
      for (int p = 0; p < 50; ++p) {
        // The prefix factor a_0(s_0) a_1(s_1) interpolated by hand.
        double prefix = 1.0;
        for (int d = 0; d < 2; ++d) {
          const lsp::tt::Bracket b = g.axis(d).bracket(states(p, d));
          prefix *= (b.w > 0) ? (1 - b.w) * f[0][d](b.lo) + b.w * f[0][d](b.lo + 1) : f[0][d](b.lo);
        }
        REQUIRE(row(res.best, p) == argmax);
        // Round-off of QR and of 6 products: well below 1e-13 relative.
        REQUIRE(res.best_value(p) == Approx(prefix * tail_max).epsilon(1e-13));
      }
    }
  }
}

TEST_CASE("beam top-k with k at least the number of entries returns all of them sorted", "[tt][optimize]") {
  const std::vector<int> sizes = {3, 4, 5};
  const TensorTrain t = sum_of(random_terms(sizes, 3, -1.0, 1.0, 41));
  std::vector<double> full = t.full();
  lsp::tt::TopKConfig cfg;
  cfg.k = 100;
  const lsp::tt::TopKResult res = lsp::tt::top_k(t, cfg);
  REQUIRE(res.k == 60);
  std::vector<char> seen(60, 0);
  for (int j = 0; j < 60; ++j) {
    const std::vector<int> idx = row(res.candidates, j);
    const long flat = index_to_flat(idx.data(), sizes);
    REQUIRE_FALSE(seen[flat]);
    seen[flat] = 1;
    REQUIRE(res.values(0, j) == Approx(full[flat]).margin(1e-13));  // entries are O(1): see above
  }
  std::sort(full.begin(), full.end(), std::greater<double>());
  for (int j = 0; j < 60; ++j) REQUIRE(res.values(0, j) == Approx(full[j]).margin(1e-13));
}

TEST_CASE("top-k checks its preconditions", "[tt][optimize]") {
  const TensorTrain t = sum_of(random_terms({4, 5, 6}, 2, 0.1, 1.0, 5));
  REQUIRE_THROWS_WITH(lsp::tt::top_k_beam(t, lsp::tt::no_prefix(2)), Contains("cores 1..2 are not right-orthonormal"));
  const TensorTrain model = lsp::tt::prepare_for_top_k(t, 0.0);
  lsp::tt::TopKConfig cfg;
  cfg.k = 0;
  REQUIRE_THROWS_WITH(lsp::tt::top_k_beam(model, lsp::tt::no_prefix(1), cfg), Contains("TopKConfig::k = 0"));
  REQUIRE_THROWS_WITH(lsp::tt::top_k_beam(model, lsp::tt::condition_prefix(model, IndexBatch::Zero(1, 3))), Contains("need [0, 3)"));
  // A prefix of a rank-1 TT used with the rank-2 model.
  const TensorTrain other = TensorTrain::constant({4, 5, 6}, 1.0);
  REQUIRE(model.rank(1) == 2);
  REQUIRE_THROWS_WITH(lsp::tt::top_k_beam(model, lsp::tt::condition_prefix(other, IndexBatch::Zero(1, 1))), Contains("rank r_1 is 2"));
}

TEST_CASE("estimate_range brackets the true extremes and positive_shift makes the TT positive", "[tt][optimize]") {
  const std::vector<int> sizes = {4, 5, 3, 4};
  const TensorTrain t = sum_of(random_terms(sizes, 3, -1.0, 1.0, 77));
  const std::vector<double> full = t.full();
  const double true_min = *std::min_element(full.begin(), full.end()), true_max = *std::max_element(full.begin(), full.end());
  const lsp::tt::EntryRange small = lsp::tt::estimate_range(t, 4);
  REQUIRE(small.min >= true_min);
  REQUIRE(small.max <= true_max);
  // Batched and single-entry evaluation do the same products; they may differ by a few ulps of the
  // O(1) entries through vectorisation, hence the 1e-14 margins.
  REQUIRE(t.at(small.argmin) == Approx(small.min).margin(1e-14));
  REQUIRE(t.at(small.argmax) == Approx(small.max).margin(1e-14));
  // A beam as wide as the tensor sees every entry.
  const lsp::tt::EntryRange all = lsp::tt::estimate_range(t, 240);
  REQUIRE(all.min == Approx(true_min).margin(1e-14));
  REQUIRE(all.max == Approx(true_max).margin(1e-14));
  const double shift = lsp::tt::positive_shift(t, 0.1, 240);
  REQUIRE(true_min + shift == Approx(0.1 * (true_max - true_min)));
}

TEST_CASE("alpha = 0 samples follow the entries", "[tt][optimize]") {
  // Two positive rank-1 terms; index 2 of dimension 1 is zero in both, so 6 of 24 cells have
  // probability 0 and must never be drawn.
  Terms terms = random_terms({3, 4, 2}, 2, 0.05, 1.0, 8);
  for (auto& term : terms) term[1](2) = 0.0;
  const TensorTrain t = sum_of(terms);
  const std::vector<double> full = t.full();
  const double total = std::accumulate(full.begin(), full.end(), 0.0);
  std::vector<double> p(full.size());
  for (std::size_t c = 0; c < p.size(); ++c) p[c] = full[c] / total;

  std::mt19937_64 rng(2024);
  const long n = 100000;
  const IndexBatch s = lsp::tt::sample_prioritized(t, static_cast<int>(n), {}, rng);
  REQUIRE(s.rows() == n);
  REQUIRE(s.cols() == 3);
  std::vector<long> counts(p.size(), 0);
  for (long q = 0; q < n; ++q) ++counts[index_to_flat(s.row(q).data(), t.sizes())];
  int cells = 0;
  const double x2 = chi_square(counts, p, n, &cells);
  REQUIRE(cells == 18);
  REQUIRE(x2 < chi_square_limit(cells - 1));

  SECTION("conditioned on the first index, per point") {
    IndexBatch first(2, 1);
    first << 0, 2;
    const lsp::tt::PrefixContraction pre = lsp::tt::condition_prefix(t, first);
    const int per = 50000;
    const IndexBatch cs = lsp::tt::sample_prioritized(t, pre, per, {}, rng);
    REQUIRE(cs.rows() == 2 * per);
    REQUIRE(cs.cols() == 2);
    for (int pt = 0; pt < 2; ++pt) {
      std::vector<double> pc(8);
      for (int c = 0; c < 8; ++c) pc[c] = full[first(pt, 0) * 8 + c];
      const double z = std::accumulate(pc.begin(), pc.end(), 0.0);
      for (double& v : pc) v /= z;
      std::vector<long> cc(8, 0);
      for (int q = 0; q < per; ++q) ++cc[cs(pt * per + q, 0) * 2 + cs(pt * per + q, 1)];
      int k = 0;
      const double xc = chi_square(cc, pc, per, &k);
      REQUIRE(k == 6);
      REQUIRE(xc < chi_square_limit(k - 1));
    }
  }
}

TEST_CASE("alpha > 0 samples the marginals raised to 1 / (1 - alpha)", "[tt][optimize]") {
  // Rank 1: the conditional marginal of dimension j is a_j(i) times a constant, so with alpha = 0.5
  // the dimensions are independent with P(i) proportional to a_j(i)^2.
  const Terms f = random_terms({4, 3, 5}, 1, 0.1, 1.0, 99);
  const TensorTrain t = TensorTrain::rank_one(f[0]);
  std::vector<double> p(60);
  for (int c = 0; c < 60; ++c) {
    const std::vector<int> idx = flat_to_index(c, t.sizes());
    p[c] = 1.0;
    for (int k = 0; k < 3; ++k) p[c] *= f[0][k](idx[k]) * f[0][k](idx[k]) / f[0][k].squaredNorm();
  }
  std::mt19937_64 rng(7);
  lsp::tt::SampleConfig cfg;
  cfg.alpha = 0.5;
  const long n = 120000;
  const IndexBatch s = lsp::tt::sample_prioritized(t, static_cast<int>(n), cfg, rng);
  std::vector<long> counts(60, 0);
  for (long q = 0; q < n; ++q) ++counts[index_to_flat(s.row(q).data(), t.sizes())];
  int cells = 0;
  const double x2 = chi_square(counts, p, n, &cells);
  REQUIRE(x2 < chi_square_limit(cells - 1));
}

TEST_CASE("alpha close to 1 concentrates on the argmax", "[tt][optimize]") {
  // Second-best / best <= 0.8 in every factor: with alpha = 0.99 (power 100) a dimension misses its
  // best index with probability <= (n - 1) 0.8^100 < 1e-9, so 10,000 draws of 3 dimensions all hit
  // the argmax except with probability < 1e-4.
  Eigen::VectorXd a(4), b(3), c(5);
  a << 0.2, 1.0, 0.5, 0.8;
  b << 0.7, 0.3, 0.56;
  c << 0.1, 0.4, 0.2, 0.9, 0.72;
  const TensorTrain t = TensorTrain::rank_one({a, b, c}) + TensorTrain::rank_one({0.01 * a, b, c});
  std::mt19937_64 rng(3);
  lsp::tt::SampleConfig cfg;
  cfg.alpha = 0.99;
  const IndexBatch s = lsp::tt::sample_prioritized(t, 10000, cfg, rng);
  for (int q = 0; q < s.rows(); ++q) REQUIRE(row(s, q) == std::vector<int>{1, 0, 3});
  // At alpha = 0 the argmax gets only its share of the mass (about 7%): hits ~ Binomial(n, p),
  // accepted within 6 standard deviations.
  cfg.alpha = 0.0;
  const int n = 10000;
  const IndexBatch s0 = lsp::tt::sample_prioritized(t, n, cfg, rng);
  long hits = 0;
  for (int q = 0; q < s0.rows(); ++q) hits += (row(s0, q) == std::vector<int>{1, 0, 3});
  const double p = a(1) / a.sum() * b(0) / b.sum() * c(3) / c.sum();
  REQUIRE(std::abs(hits - n * p) < 6.0 * std::sqrt(n * p * (1 - p)));
}

TEST_CASE("sampling is reproducible: same seed, same samples, any thread count", "[tt][optimize]") {
  const TensorTrain t = sum_of(random_terms({6, 5, 7, 4}, 3, 0.0, 1.0, 12));
  lsp::tt::SampleConfig cfg;
  cfg.alpha = 0.3;
  const int threads = omp_get_max_threads();
  std::mt19937_64 r1(42), r2(42), r3(43);
  omp_set_num_threads(1);
  const IndexBatch a = lsp::tt::sample_prioritized(t, 5000, cfg, r1);
  omp_set_num_threads(2);
  const IndexBatch b = lsp::tt::sample_prioritized(t, 5000, cfg, r2);
  omp_set_num_threads(threads);
  const IndexBatch c = lsp::tt::sample_prioritized(t, 5000, cfg, r3);
  REQUIRE(a == b);
  REQUIRE_FALSE(a == c);
  // The caller's generator advanced by exactly one draw per sample.
  std::mt19937_64 r4(42);
  r4.discard(5000);
  REQUIRE(r1() == r4());
}

TEST_CASE("sampling rejects bad alpha and negative TTs", "[tt][optimize]") {
  const TensorTrain t = sum_of(random_terms({3, 4}, 2, 0.1, 1.0, 1));
  std::mt19937_64 rng(1);
  lsp::tt::SampleConfig cfg;
  cfg.alpha = 1.0;
  REQUIRE_THROWS_WITH(lsp::tt::sample_prioritized(t, 10, cfg, rng), Contains("SampleConfig::alpha = 1 is outside [0, 1)"));
  cfg.alpha = -0.1;
  REQUIRE_THROWS_WITH(lsp::tt::sample_prioritized(t, 10, cfg, rng), Contains("SampleConfig::alpha = -0.1 is outside [0, 1)"));
  // Minus the mean entry: the first marginals (row sums) add up to 0 and differ, so the largest is
  // positive and some other is negative.
  const TensorTrain neg = t - TensorTrain::constant(t.sizes(), t.sum() / 12.0);
  REQUIRE_THROWS_WITH(lsp::tt::sample_prioritized(neg, 200, {}, rng), Contains("nonnegative TT"));
  REQUIRE_THROWS_WITH(lsp::tt::sample_prioritized(0.0 * t, 5, {}, rng), Contains("positive mass"));
}

TEST_CASE("top-k breaks ties deterministically: lower beam position, then lower index", "[tt][optimize]") {
  // A constant tensor whose trailing cores are exactly right-orthonormal (four entries 0.5), so
  // every score ties exactly and the order is decided by the tie-break alone.
  const TensorTrain t = TensorTrain::rank_one({Eigen::VectorXd::Constant(3, 2.0), Eigen::VectorXd::Constant(4, 0.5), Eigen::VectorXd::Constant(4, 0.5)});
  REQUIRE(lsp::tt::right_orthonormality_error(t, 1) == 0.0);
  lsp::tt::TopKConfig cfg;
  cfg.k = 3;
  const lsp::tt::TopKResult res = lsp::tt::top_k_beam(t, lsp::tt::no_prefix(1), cfg);
  REQUIRE(row(res.candidates, 0) == std::vector<int>{0, 0, 0});
  REQUIRE(row(res.candidates, 1) == std::vector<int>{0, 0, 1});
  REQUIRE(row(res.candidates, 2) == std::vector<int>{0, 0, 2});
  for (int j = 0; j < 3; ++j) REQUIRE(res.values(0, j) == 0.5);  // products of powers of 2: exact
}

TEST_CASE("batched beam search equals one search per point", "[tt][optimize]") {
  // 300 states span several blocks of points; each must get exactly what a search of its own gets.
  const Grid g = uniform_grid(5, 7, -1, 1);
  const TensorTrain t = sum_of(random_terms(g.sizes(), 4, 0.0, 1.0, 123));
  const TensorTrain model = lsp::tt::prepare_for_top_k(t, 0.0);
  const PointBatch states = random_points(g.slice(0, 2), 300, 9);
  lsp::tt::TopKConfig cfg;
  cfg.k = 7;
  const lsp::tt::TopKResult all = lsp::tt::top_k_beam(model, lsp::tt::condition_prefix(model, g, states), cfg);
  for (int p = 0; p < states.rows(); ++p) {
    const lsp::tt::TopKResult one = lsp::tt::top_k_beam(model, lsp::tt::condition_prefix(model, g, states.row(p)), cfg);
    INFO("point " << p);
    REQUIRE(one.candidates == all.candidates.middleRows(p * cfg.k, cfg.k));
    // Products of different shapes may sum in a different order: a few ulps of O(1) values.
    REQUIRE((one.values.row(0) - all.values.row(p)).cwiseAbs().maxCoeff() < 1e-13);
  }
}
