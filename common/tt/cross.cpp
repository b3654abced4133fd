#include "common/tt/cross.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace lsp::tt {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Position of each row of `now` in `before` (-1 when absent). Sets hold at most rmax + kick_rank rows,
// so a linear scan is cheaper than hashing multi-indices.
std::vector<int> match_rows(const IndexBatch& now, const IndexBatch& before) {
  std::vector<int> pos(static_cast<std::size_t>(now.rows()), -1);
  if (now.cols() != before.cols()) return pos;
  for (Index a = 0; a < now.rows(); ++a) {
    // Rows that survive a sweep usually keep their place: try it first.
    if (a < before.rows() && now.row(a) == before.row(a)) {
      pos[a] = static_cast<int>(a);
      continue;
    }
    for (Index b = 0; b < before.rows(); ++b)
      if (now.row(a) == before.row(b)) {
        pos[a] = static_cast<int>(b);
        break;
      }
  }
  return pos;
}

// Former pivots are kept while their residual is at least this fraction of the largest (see prrlu).
// Measured on the lsp-bench cases: 0.5 cuts evaluations by 2-2.5x against 1 (always the largest pivot)
// with the same accuracy; 0.2 saves little more.
constexpr double kSticky = 0.5;

struct LuPivots {
  std::vector<Index> rows, cols;
};

// Partial rank-revealing LU with full pivoting: repeatedly take the largest residual entry as pivot and
// eliminate it, until max_rank pivots or the largest residual is <= abs_tol. m is overwritten by the residual.
// Sticky pivots: a `preferred` row (column if !along_rows) — a former pivot — is taken instead while its
// largest residual is >= sticky * the global largest, so pivot sets settle and cached fibres stay valid;
// a pivot within a factor `sticky` of the maximum keeps the interpolation well conditioned.
LuPivots prrlu(MatrixXd& m, double abs_tol, int max_rank, const std::vector<Index>& preferred, bool along_rows, double sticky) {
  LuPivots p;
  VectorXd col(m.rows());
  Eigen::RowVectorXd row(m.cols());
  std::vector<char> done(preferred.size(), 0);
  Index i = 0, j = 0;
  double v = m.size() ? m.cwiseAbs().maxCoeff(&i, &j) : 0.0;
  for (int s = 0; s < max_rank; ++s) {
    if (!(v > abs_tol)) break;
    double best = -1.0;
    std::size_t best_q = 0;
    Index bi = 0, bj = 0;
    for (std::size_t q = 0; q < preferred.size(); ++q) {
      if (done[q]) continue;
      Index other = 0;
      const double w = along_rows ? m.row(preferred[q]).cwiseAbs().maxCoeff(&other) : m.col(preferred[q]).cwiseAbs().maxCoeff(&other);
      if (w > best) {
        best = w;
        best_q = q;
        bi = along_rows ? preferred[q] : other;
        bj = along_rows ? other : preferred[q];
      }
    }
    if (best >= sticky * v && best > abs_tol) {
      done[best_q] = 1;
      i = bi;
      j = bj;
    }
    p.rows.push_back(i);
    p.cols.push_back(j);
    col = m.col(j);
    row = m.row(i) / m(i, j);
    col(i) = 0.0;  // row i and column j become exact zeros, so a pivot can never be chosen twice
    row(j) = 0.0;
    m.row(i).setZero();
    m.col(j).setZero();
    // Rank-1 update fused with the search for the next largest residual (one pass over m).
    v = 0.0;
    const Index rows = m.rows();
    for (Index c = 0; c < m.cols(); ++c) {
      double* mc = m.col(c).data();
      const double rc = row(c);
      if (rc != 0.0)
        for (Index q = 0; q < rows; ++q) mc[q] -= col(q) * rc;
      for (Index q = 0; q < rows; ++q)
        if (std::abs(mc[q]) > v) {
          v = std::abs(mc[q]);
          i = q;
          j = c;
        }
    }
  }
  return p;
}

// Extra (kick) indices among [0, n) \ taken, `count` of them if possible: first the `previous` candidates
// (indices of the bond's former pivot set that still exist, in their old order) so that pivot sets reach a
// fixed point and converged sweeps reuse their fibres, then random ones.
std::vector<Index> kick_indices(Index n, const std::vector<Index>& taken, const std::vector<Index>& previous, int count, std::mt19937_64& rng) {
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  for (Index t : taken) used[t] = 1;
  std::vector<Index> out;
  for (Index q : previous) {
    if (static_cast<int>(out.size()) >= count) break;
    if (q >= 0 && !used[q]) {
      used[q] = 1;
      out.push_back(q);
    }
  }
  if (static_cast<int>(out.size()) >= count) return out;
  std::vector<Index> pool;
  pool.reserve(static_cast<std::size_t>(n));
  for (Index q = 0; q < n; ++q)
    if (!used[q]) pool.push_back(q);
  const Index extra = std::min<Index>(count - static_cast<int>(out.size()), static_cast<Index>(pool.size()));
  for (Index s = 0; s < extra; ++s) {
    std::uniform_int_distribution<Index> pick(s, static_cast<Index>(pool.size()) - 1);
    std::swap(pool[s], pool[pick(rng)]);
    out.push_back(pool[s]);
  }
  return out;
}

void check_options(const CrossOptions& o) {
  check_fields(cross_option_fields(), o, "cross: CrossOptions");
  if (o.test_points <= o.initial_rank)
    throw std::invalid_argument("cross: CrossOptions.test_points = " + std::to_string(o.test_points) + ", must be > initial_rank = " +
                                std::to_string(o.initial_rank) + " (the seeds leave the held-out set)");
}

class Cross {
 public:
  Cross(const std::vector<int>& sizes, const BatchFunction& f, const CrossOptions& options)
      : n_(sizes), d_(static_cast<int>(sizes.size())), f_(f), opt_(options), rng_(options.seed) {}

  CrossResult run(const CrossPivots* warm_start);

 private:
  struct Fiber {
    IndexBatch left, right;  // the pivot sets the values were evaluated on
    MatrixXd values;         // (rows(left) n_k) x rows(right), row a + rows(left) i
    bool valid = false;
  };

  void evaluate(const IndexBatch& points, Eigen::Ref<VectorXd> out);
  void update_fiber(int k);
  void select_left(int k);
  void select_right(int k);
  void start_pivots(const CrossPivots* warm_start);
  double test_error(const TensorTrain& tt) const;
  double pivot_abs_tol() const { return opt_.pivot_tol * opt_.eps * fmax_; }
  // A bond whose fibre needed all its `available` columns (rows) may have a larger rank: grow it
  // geometrically, so reaching rank R takes O(log R) sweeps instead of R / kick_rank.
  int kick_count(Index rank, Index available) const {
    if (rank < available || rank >= opt_.rmax) return opt_.kick_rank;
    return std::max(opt_.kick_rank, static_cast<int>(std::ceil(opt_.kick_growth * static_cast<double>(rank))));
  }

  std::vector<int> n_;
  int d_;
  const BatchFunction& f_;
  CrossOptions opt_;
  std::mt19937_64 rng_;

  // left_[k]: prefixes over dimensions 0..k-1 feeding core k (left_[0] is the empty prefix, 1 x 0);
  // right_[k]: suffixes over k+1..d-1 feeding core k (right_[d-1] is 1 x 0). The leading *_piv_[k] rows
  // are pivots (used by the TT), the remaining ones are kick indices (only explored).
  std::vector<IndexBatch> left_, right_;
  std::vector<int> left_piv_, right_piv_;
  std::vector<Fiber> fiber_;
  std::vector<MatrixXd> cores_;

  IndexBatch test_idx_;
  VectorXd test_val_;
  double fmax_ = 0.0;
  long evaluations_ = 0;
  // While the held-out error is >= eps the kick indices are drawn afresh (exploration: a fixed point of
  // the pivot sets can stall above eps); once below eps they are kept, so confirming sweeps reuse fibres.
  bool explore_ = true;
};

void Cross::evaluate(const IndexBatch& points, Eigen::Ref<VectorXd> out) {
  const Index n = points.rows();
  if (n == 0) return;
  evaluations_ += n;
  const int threads = opt_.parallel_black_box ? static_cast<int>(std::min<Index>(omp_get_max_threads(), n / opt_.min_parallel_batch)) : 1;
  if (threads <= 1) {
    f_(points, out);
  } else {
    // f is documented thread-safe when parallel_black_box; exceptions must not leave the parallel region.
    std::exception_ptr error;
    const Index chunk = (n + threads - 1) / threads;
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (int t = 0; t < threads; ++t) {
      const Index begin = t * chunk, count = std::min(chunk, n - begin);
      if (count <= 0) continue;
      try {
        IndexBatch part = points.middleRows(begin, count);
        f_(part, out.segment(begin, count));
      } catch (...) {
#pragma omp critical(lsp_cross_error)
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
  }
  for (Index p = 0; p < n; ++p) {
    if (!std::isfinite(out(p))) {
      std::string where;
      for (int k = 0; k < d_; ++k) where += (k ? "," : "") + std::to_string(points(p, k));
      throw std::runtime_error("cross: black box returned " + std::to_string(out(p)) + " at index (" + where + ")");
    }
    fmax_ = std::max(fmax_, std::abs(out(p)));
  }
}

// Fibre of core k on left_[k] x [n_k] x right_[k]; entries already known from the cached fibre are copied.
void Cross::update_fiber(int k) {
  const IndexBatch& L = left_[k];
  const IndexBatch& R = right_[k];
  const Index rl = L.rows(), rr = R.rows(), n = n_[k];
  Fiber& cache = fiber_[k];
  std::vector<int> ma, mb;
  if (cache.valid) {
    ma = match_rows(L, cache.left);
    mb = match_rows(R, cache.right);
  }
  const Index old_rl = cache.valid ? cache.left.rows() : 0;
  MatrixXd values(rl * n, rr);
  std::vector<Index> missing;  // linear positions in values (column-major)
  missing.reserve(static_cast<std::size_t>(values.size()));
  for (Index b = 0; b < rr; ++b) {
    const int ob = cache.valid ? mb[b] : -1;
    for (Index i = 0; i < n; ++i)
      for (Index a = 0; a < rl; ++a) {
        const Index row = a + rl * i;
        if (ob >= 0 && ma[a] >= 0)
          values(row, b) = cache.values(ma[a] + old_rl * i, ob);
        else
          missing.push_back(row + values.rows() * b);
      }
  }
  if (!missing.empty()) {
    IndexBatch points(static_cast<Index>(missing.size()), d_);
    for (Index p = 0; p < points.rows(); ++p) {
      const Index row = missing[p] % values.rows(), b = missing[p] / values.rows();
      const Index a = row % rl, i = row / rl;
      points.row(p).head(k) = L.row(a);
      points(p, k) = static_cast<int>(i);
      points.row(p).tail(d_ - 1 - k) = R.row(b);
    }
    VectorXd out(points.rows());
    evaluate(points, out);
    for (Index p = 0; p < points.rows(); ++p) values.data()[missing[p]] = out(p);
  }
  cache.left = L;
  cache.right = R;
  cache.values = std::move(values);
  cache.valid = true;
}

// Left-to-right step at core k < d-1: pivots of the fibre's rows give left_[k+1] and the
// left-interpolating core k (rows: pivot prefixes of left_[k] x n_k, columns: the new pivots).
void Cross::select_left(int k) {
  const MatrixXd& F = fiber_[k].values;
  const Index rl = left_[k].rows(), n = n_[k], rr = right_[k].rows();
  // Former rows of left_[k+1] as rows of this fibre (prefix in left_[k], then the index of dimension k).
  std::vector<Index> previous, former_pivots;
  if (left_[k + 1].cols() == k + 1) {
    const std::vector<int> pos = match_rows(left_[k + 1].leftCols(k), left_[k]);
    for (Index s = 0; s < left_[k + 1].rows(); ++s)
      if (pos[s] >= 0) {
        previous.push_back(pos[s] + rl * left_[k + 1](s, k));
        if (s < left_piv_[k + 1]) former_pivots.push_back(previous.back());
      }
  }
  MatrixXd residual = F;
  LuPivots p = prrlu(residual, pivot_abs_tol(), static_cast<int>(std::min<Index>(opt_.rmax, std::min(rl * n, rr))), former_pivots, true, kSticky);
  const bool zero = p.rows.empty();
  if (zero) p = LuPivots{{0}, {0}};  // all-zero fibre: rank-1 zero core, keep one pivot as a placeholder
  const Index r = static_cast<Index>(p.rows.size());
  const Index pl = left_piv_[k];

  MatrixXd sub(pl * n, r);
  for (Index j = 0; j < r; ++j)
    for (Index i = 0; i < n; ++i) sub.col(j).segment(pl * i, pl) = F.col(p.cols[j]).segment(rl * i, pl);
  if (zero) {
    cores_[k] = MatrixXd::Zero(pl * n, 1);
  } else {
    MatrixXd pivot(r, r);
    for (Index s = 0; s < r; ++s)
      for (Index j = 0; j < r; ++j) pivot(s, j) = F(p.rows[s], p.cols[j]);
    // core = sub * pivot^{-1}; prrLU pivots keep the pivot matrix well conditioned.
    cores_[k] = pivot.transpose().partialPivLu().solve(sub.transpose()).transpose();
  }

  if (explore_) previous.clear();
  std::vector<Index> rows = p.rows;
  for (Index q : kick_indices(rl * n, p.rows, previous, kick_count(r, rr), rng_)) rows.push_back(q);
  IndexBatch next(static_cast<Index>(rows.size()), k + 1);
  for (Index s = 0; s < next.rows(); ++s) {
    next.row(s).head(k) = left_[k].row(rows[s] % rl);
    next(s, k) = static_cast<int>(rows[s] / rl);
  }
  left_[k + 1] = std::move(next);
  left_piv_[k + 1] = static_cast<int>(r);
}

// Right-to-left step at core k > 0: the fibre as an rl x (n_k rr) matrix (column i rr + b); pivots of its
// columns give right_[k-1] and the right-interpolating core k.
void Cross::select_right(int k) {
  const MatrixXd& F = fiber_[k].values;
  const Index rl = left_[k].rows(), n = n_[k], rr = right_[k].rows();
  MatrixXd m(rl, n * rr);
  for (Index i = 0; i < n; ++i)
    for (Index b = 0; b < rr; ++b) m.col(i * rr + b) = F.col(b).segment(rl * i, rl);
  // Former columns of right_[k-1] as columns of this fibre (index of dimension k, then suffix in right_[k]).
  std::vector<Index> previous, former_pivots;
  if (right_[k - 1].cols() == d_ - k) {
    const std::vector<int> pos = match_rows(right_[k - 1].rightCols(d_ - 1 - k), right_[k]);
    for (Index s = 0; s < right_[k - 1].rows(); ++s)
      if (pos[s] >= 0) {
        previous.push_back(right_[k - 1](s, 0) * rr + pos[s]);
        if (s < right_piv_[k - 1]) former_pivots.push_back(previous.back());
      }
  }
  MatrixXd residual = m;
  LuPivots p = prrlu(residual, pivot_abs_tol(), static_cast<int>(std::min<Index>(opt_.rmax, std::min(rl, n * rr))), former_pivots, false, kSticky);
  const bool zero = p.rows.empty();
  if (zero) p = LuPivots{{0}, {0}};
  const Index r = static_cast<Index>(p.rows.size());
  const Index pr = right_piv_[k];

  MatrixXd core(r * n, pr);
  if (zero) {
    core.setZero();
  } else {
    MatrixXd pivot(r, r), sub(r, n * pr);
    for (Index s = 0; s < r; ++s) {
      for (Index j = 0; j < r; ++j) pivot(s, j) = m(p.rows[s], p.cols[j]);
      for (Index i = 0; i < n; ++i) sub.row(s).segment(i * pr, pr) = m.row(p.rows[s]).segment(i * rr, pr);
    }
    const MatrixXd g = pivot.partialPivLu().solve(sub);  // r x (n pr), column i pr + b
    for (Index i = 0; i < n; ++i) core.middleRows(i * r, r) = g.middleCols(i * pr, pr);
  }
  cores_[k] = std::move(core);

  if (explore_) previous.clear();
  std::vector<Index> cols = p.cols;
  for (Index q : kick_indices(n * rr, p.cols, previous, kick_count(r, rl), rng_)) cols.push_back(q);
  IndexBatch next(static_cast<Index>(cols.size()), d_ - k);
  for (Index s = 0; s < next.rows(); ++s) {
    next(s, 0) = static_cast<int>(cols[s] / rr);
    next.row(s).tail(d_ - 1 - k) = right_[k].row(cols[s] % rr);
  }
  right_[k - 1] = std::move(next);
  right_piv_[k - 1] = static_cast<int>(r);
}

void Cross::start_pivots(const CrossPivots* warm_start) {
  left_.assign(d_, IndexBatch());
  right_.assign(d_, IndexBatch());
  left_piv_.assign(d_, 1);
  right_piv_.assign(d_, 1);
  left_[0] = IndexBatch(1, 0);
  right_[d_ - 1] = IndexBatch(1, 0);
  if (warm_start) {
    if (static_cast<int>(warm_start->right.size()) != d_ - 1)
      throw std::invalid_argument("cross: warm_start.right has " + std::to_string(warm_start->right.size()) + " sets, expected d - 1 = " + std::to_string(d_ - 1));
    for (int k = 0; k < d_ - 1; ++k) {
      const IndexBatch& J = warm_start->right[k];
      if (J.rows() < 1 || J.cols() != d_ - 1 - k)
        throw std::invalid_argument("cross: warm_start.right[" + std::to_string(k) + "] is " + std::to_string(J.rows()) + "x" + std::to_string(J.cols()) +
                                    ", expected >= 1 rows and " + std::to_string(d_ - 1 - k) + " columns");
      for (Index s = 0; s < J.rows(); ++s)
        for (Index c = 0; c < J.cols(); ++c)
          if (J(s, c) < 0 || J(s, c) >= n_[k + 1 + c])
            throw std::invalid_argument("cross: warm_start.right[" + std::to_string(k) + "] has index " + std::to_string(J(s, c)) + " in dimension " +
                                        std::to_string(k + 1 + c) + ", allowed [0, " + std::to_string(n_[k + 1 + c]) + ")");
      right_[k] = J.topRows(std::min<Index>(J.rows(), opt_.rmax));
      right_piv_[k] = static_cast<int>(right_[k].rows());
    }
    // Left pivots are optional: they only make the first left-to-right sweep prefer them (sticky pivots).
    if (!warm_start->left.empty()) {
      if (static_cast<int>(warm_start->left.size()) != d_ - 1)
        throw std::invalid_argument("cross: warm_start.left has " + std::to_string(warm_start->left.size()) + " sets, expected 0 or d - 1 = " + std::to_string(d_ - 1));
      for (int k = 0; k < d_ - 1; ++k) {
        const IndexBatch& I = warm_start->left[k];
        if (I.cols() != k + 1)
          throw std::invalid_argument("cross: warm_start.left[" + std::to_string(k) + "] has " + std::to_string(I.cols()) + " columns, expected " + std::to_string(k + 1));
        for (Index s = 0; s < I.rows(); ++s)
          for (Index c = 0; c < I.cols(); ++c)
            if (I(s, c) < 0 || I(s, c) >= n_[c])
              throw std::invalid_argument("cross: warm_start.left[" + std::to_string(k) + "] has index " + std::to_string(I(s, c)) + " in dimension " +
                                          std::to_string(c) + ", allowed [0, " + std::to_string(n_[c]) + ")");
        left_[k + 1] = I;
        left_piv_[k + 1] = static_cast<int>(I.rows());
      }
    }
    return;
  }
  // Cold start: suffixes of the held-out points with the largest |f| (distinct per bond); those points
  // then leave the held-out set so the error estimate stays honest.
  std::vector<Index> order(static_cast<std::size_t>(test_idx_.rows()));
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return std::abs(test_val_(a)) > std::abs(test_val_(b)); });
  const Index used = opt_.initial_rank;  // < test_points (checked)
  for (int k = 0; k < d_ - 1; ++k) {
    IndexBatch J(used, d_ - 1 - k);
    Index count = 0;
    for (Index s = 0; s < used; ++s) {
      const auto suffix = test_idx_.row(order[s]).tail(d_ - 1 - k);
      bool seen = false;
      for (Index t = 0; t < count && !seen; ++t) seen = (J.row(t) == suffix);
      if (!seen) J.row(count++) = suffix;
    }
    right_[k] = J.topRows(count);
    right_piv_[k] = static_cast<int>(count);
  }
  {
    std::vector<char> drop(static_cast<std::size_t>(test_idx_.rows()), 0);
    for (Index s = 0; s < used; ++s) drop[order[s]] = 1;
    IndexBatch idx(test_idx_.rows() - used, d_);
    VectorXd val(idx.rows());
    Index q = 0;
    for (Index p = 0; p < test_idx_.rows(); ++p)
      if (!drop[p]) {
        idx.row(q) = test_idx_.row(p);
        val(q++) = test_val_(p);
      }
    test_idx_ = std::move(idx);
    test_val_ = std::move(val);
  }
}

double Cross::test_error(const TensorTrain& tt) const {
  const double err = (tt.eval(test_idx_) - test_val_).cwiseAbs().maxCoeff();
  if (fmax_ == 0.0) return err == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return err / fmax_;
}

CrossResult Cross::run(const CrossPivots* warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  CrossResult result;

  if (d_ == 1) {  // one dimension: the tensor is the vector of all values, exactly
    IndexBatch all(n_[0], 1);
    for (int i = 0; i < n_[0]; ++i) all(i, 0) = i;
    VectorXd v(n_[0]);
    evaluate(all, v);
    result.tt = TensorTrain({MatrixXd(v)}, n_);
    result.stats = CrossStats{evaluations_, 1, result.tt.ranks(), 0.0, true, elapsed()};
    return result;
  }

  test_idx_.resize(opt_.test_points, d_);
  for (Index p = 0; p < test_idx_.rows(); ++p)
    for (int k = 0; k < d_; ++k) test_idx_(p, k) = std::uniform_int_distribution<int>(0, n_[k] - 1)(rng_);
  test_val_.resize(test_idx_.rows());
  evaluate(test_idx_, test_val_);

  start_pivots(warm_start);
  fiber_.assign(d_, Fiber());
  cores_.assign(d_, MatrixXd());

  std::vector<int> previous_ranks[2];  // ranks after the last and the second-to-last sweep
  int streak = 0;
  CrossStats& stats = result.stats;
  for (int sweep = 0; sweep < opt_.max_sweeps; ++sweep) {
    if (sweep % 2 == 0) {
      for (int k = 0; k < d_ - 1; ++k) {
        update_fiber(k);
        select_left(k);
      }
      update_fiber(d_ - 1);
      const Index pl = left_piv_[d_ - 1], rl = left_[d_ - 1].rows(), n = n_[d_ - 1];
      MatrixXd last(pl * n, 1);
      for (Index i = 0; i < n; ++i) last.col(0).segment(pl * i, pl) = fiber_[d_ - 1].values.col(0).segment(rl * i, pl);
      cores_[d_ - 1] = std::move(last);
    } else {
      for (int k = d_ - 1; k > 0; --k) {
        update_fiber(k);
        select_right(k);
      }
      update_fiber(0);
      cores_[0] = fiber_[0].values.leftCols(right_piv_[0]);
    }
    TensorTrain tt(cores_, n_);
    const std::vector<int> ranks = tt.ranks();
    const double err = test_error(tt);
    // Unchanged: equal to the previous sweep's ranks or to those of the previous sweep in the same
    // direction (the two directions may reveal a bond's rank differently, then ranks alternate forever).
    const bool unchanged = ranks == previous_ranks[0] || ranks == previous_ranks[1];
    streak = err < opt_.eps ? (unchanged ? streak + 1 : 1) : 0;
    previous_ranks[1] = std::move(previous_ranks[0]);
    previous_ranks[0] = ranks;
    explore_ = !(err < opt_.eps);
    result.tt = std::move(tt);
    stats = CrossStats{evaluations_, sweep + 1, ranks, err, streak >= opt_.converged_sweeps, elapsed()};
    if (opt_.on_sweep) opt_.on_sweep(stats);
    if (stats.converged) break;
  }

  result.pivots.left.resize(d_ - 1);
  result.pivots.right.resize(d_ - 1);
  for (int k = 0; k < d_ - 1; ++k) {
    result.pivots.left[k] = left_[k + 1].topRows(left_piv_[k + 1]);
    result.pivots.right[k] = right_[k].topRows(right_piv_[k]);
  }
  stats.seconds = elapsed();
  return result;
}

}  // namespace

const std::vector<ConfigField<CrossOptions>>& cross_option_fields() {
  using F = ConfigField<CrossOptions>;
  using O = CrossOptions;
  const double big = std::numeric_limits<int>::max(), inf = std::numeric_limits<double>::infinity();
  static const std::vector<F> f = {F::integer("rmax", &O::rmax, 1, big),
                                   F::number("eps", &O::eps, 0.0, inf, true, true),
                                   F::number("pivot_tol", &O::pivot_tol, 0.0, 1.0, true, false),
                                   F::integer("max_sweeps", &O::max_sweeps, 1, big),
                                   F::integer("converged_sweeps", &O::converged_sweeps, 1, big),
                                   F::integer("test_points", &O::test_points, 1, big),
                                   F::integer("kick_rank", &O::kick_rank, 1, big),
                                   F::number("kick_growth", &O::kick_growth, 0.0, 4.0),
                                   F::integer("initial_rank", &O::initial_rank, 1, big),
                                   F::integer("min_parallel_batch", &O::min_parallel_batch, 1, big)};
  return f;
}

CrossResult cross(const std::vector<int>& sizes, const BatchFunction& f, const CrossOptions& options, const CrossPivots* warm_start) {
  check_options(options);
  if (sizes.empty()) throw std::invalid_argument("cross: sizes is empty, need at least one dimension");
  for (std::size_t k = 0; k < sizes.size(); ++k)
    if (sizes[k] < 1) throw std::invalid_argument("cross: sizes[" + std::to_string(k) + "] = " + std::to_string(sizes[k]) + ", must be >= 1");
  if (!f) throw std::invalid_argument("cross: the black box f is empty");
  Cross engine(sizes, f, options);
  return engine.run(warm_start);
}

}  // namespace lsp::tt
