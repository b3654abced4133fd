#include "planner/core/folded_tt.hpp"

#include "common/tt/slice_product.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lsp::planner {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// The interpolated slice of core k at coordinate v (the bracket rule of TensorTrain::eval).
MatrixXd slice_at(const tt::TensorTrain& tt, const tt::Grid& grid, int k, double v) {
  const tt::Bracket br = grid.axis(k).bracket(v);
  if (br.w > 0.0) return (1.0 - br.w) * tt.slice(k, br.lo) + br.w * tt.slice(k, br.lo + 1);
  return tt.slice(k, br.lo);
}

}  // namespace

void FoldedTt::build(const tt::TensorTrain& tt, const tt::Grid& grid, const tt::PointBatch& x) {
  const int d = tt.dims();
  tt_ = &tt;
  values_.assign(d, 0.0);
  for (int k = 0; k < d; ++k)
    if (constant_[k]) values_[k] = x(0, k);
  cols_.clear(), r0_.clear(), r1_.clear(), slices_.clear();
  // Walk the chain: constant cores before the first varying one multiply into `left`, those after a
  // varying core into `right`, which is folded into that core's slices when the next one starts.
  MatrixXd left = MatrixXd::Ones(1, 1), right;
  int open = -1;  // the varying core whose right neighbours are being collected
  auto close = [&]() {
    const int k = open;
    const int n = tt.size(k);
    const bool first = cols_.empty();
    const MatrixXd& L = first ? left : MatrixXd();
    const int r0 = first ? 1 : tt.rank(k), r1 = static_cast<int>(right.cols());
    std::vector<double> s(static_cast<std::size_t>(n) * r0 * r1);
    for (int i = 0; i < n; ++i) {
      const MatrixXd m = first ? MatrixXd(L * tt.slice(k, i) * right) : MatrixXd(tt.slice(k, i) * right);
      for (int a = 0; a < r0; ++a)
        for (int b = 0; b < r1; ++b) s[(static_cast<std::size_t>(i) * r0 + a) * r1 + b] = m(a, b);
    }
    cols_.push_back(k), r0_.push_back(r0), r1_.push_back(r1), slices_.push_back(std::move(s));
  };
  for (int k = 0; k < d; ++k) {
    if (constant_[k]) {
      const MatrixXd m = slice_at(tt, grid, k, values_[k]);
      if (open < 0) left = left * m;
      else right = right * m;
      continue;
    }
    if (open >= 0) close();
    open = k;
    right = MatrixXd::Identity(tt.rank(k + 1), tt.rank(k + 1));
  }
  if (open >= 0) close();
  scalar_ = open < 0 ? left(0, 0) : 0.0;
  rmax_ = 1;
  for (std::size_t j = 0; j < cols_.size(); ++j) rmax_ = std::max({rmax_, r0_[j], r1_[j]});
}

void FoldedTt::add_eval(const tt::TensorTrain& tt, const tt::Grid& grid, const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> out) {
  const int d = tt.dims();
  const Index n = x.rows();
  if (x.cols() != d || grid.dims() != d || out.size() != n)
    throw std::invalid_argument("FoldedTt: batch has " + std::to_string(x.cols()) + " columns and " + std::to_string(n) +
                                " rows; the TT has " + std::to_string(d) + " dimensions, the output " + std::to_string(out.size()) + " entries");
  if (n == 0) return;
  std::vector<char> constant(d, 1);
  for (int k = 0; k < d; ++k) {
    const double v = x(0, k);
    for (Index p = 1; p < n; ++p)
      if (x(p, k) != v) {
        constant[k] = 0;
        break;
      }
  }
  bool same = tt_ == &tt && constant == constant_;
  for (int k = 0; k < d && same; ++k) same = !constant[k] || values_[k] == x(0, k);
  if (!same) {
    constant_ = constant;
    build(tt, grid, x);
  }
  if (cols_.empty()) {
    out.array() += scalar_;
    return;
  }
  int m = static_cast<int>(cols_.size());
  // A last varying column with few distinct values (a push's relative yaw when the goal yaw is one of
  // four flush orientations) merges into the core before it, per value: its slices times the last
  // core's interpolated vector, so each point then walks one core less. Worth it when building the
  // merged slices (n_nodes x values of them) is cheaper than the points' work.
  const int last = m - 1;
  bool merged = false;
  if (m >= 2) {
    const int kb = cols_[last - 1];
    const int nodes = tt.size(kb);
    distinct_.clear();
    which_.resize(n);
    const int max_values = static_cast<int>(std::min<Index>(kMaxMergedValues, n / std::max(1, nodes)));
    bool few = max_values >= 1;
    for (Index p = 0; p < n && few; ++p) {
      const double v = x(p, cols_[last]);
      int q = 0;
      while (q < static_cast<int>(distinct_.size()) && distinct_[q] != v) ++q;
      if (q == static_cast<int>(distinct_.size())) {
        if (q >= max_values) few = false;
        else distinct_.push_back(v);
      }
      which_[p] = q;
    }
    if (few) {
      merged = true;
      const int r0 = r0_[last - 1], r1 = r1_[last - 1], nq = static_cast<int>(distinct_.size());
      // u_q: the last core (r1 x 1) at value q, interpolated as in eval.
      std::vector<double> u(static_cast<std::size_t>(nq) * r1);
      const int rl = r0_[last];
      for (int q = 0; q < nq; ++q) {
        const tt::Bracket br = grid.axis(cols_[last]).bracket(distinct_[q]);
        const double* lo = slices_[last].data() + static_cast<Index>(br.lo) * rl;
        for (int c = 0; c < rl; ++c) u[static_cast<std::size_t>(q) * r1 + c] = br.w > 0.0 ? (1.0 - br.w) * lo[c] + br.w * lo[rl + c] : lo[c];
      }
      merged_.assign(static_cast<std::size_t>(nodes) * nq * r0, 0.0);
      for (int i = 0; i < nodes; ++i)
        for (int q = 0; q < nq; ++q) {
          double* dst = merged_.data() + (static_cast<std::size_t>(i) * nq + q) * r0;
          const double* sl = slices_[last - 1].data() + static_cast<Index>(i) * r0 * r1;
          for (int a = 0; a < r0; ++a) {
            double acc = 0.0;
            for (int c = 0; c < r1; ++c) acc += sl[static_cast<Index>(a) * r1 + c] * u[static_cast<std::size_t>(q) * r1 + c];
            dst[a] = acc;
          }
        }
      m = last - 1;  // the plain cores; the merged one follows
    }
  }
  const int nq = static_cast<int>(distinct_.size());
#pragma omp parallel if (n >= 2048)
  {
    std::vector<double> a(rmax_), b(rmax_);
#pragma omp for schedule(static)
    for (Index p = 0; p < n; ++p) {
      a[0] = 1.0;
      for (int j = 0; j < m; ++j) {
        const int r0 = r0_[j], r1 = r1_[j];
        const tt::Bracket br = grid.axis(cols_[j]).bracket(x(p, cols_[j]));
        const double* lo = slices_[j].data() + static_cast<Index>(br.lo) * r0 * r1;
        if (br.w > 0.0)
          tt::times_mixed_slice(a.data(), lo, lo + static_cast<Index>(r0) * r1, br.w, r0, r1, b.data());
        else
          tt::times_slice(a.data(), lo, r0, r1, b.data());
        std::swap(a, b);
      }
      if (merged) {
        const int r0 = r0_[m];
        const tt::Bracket br = grid.axis(cols_[m]).bracket(x(p, cols_[m]));
        const double* lo = merged_.data() + (static_cast<std::size_t>(br.lo) * nq + which_[p]) * r0;
        const double* hi = lo + static_cast<std::size_t>(nq) * r0;
        double v = 0.0;
        if (br.w > 0.0) {
          const double wl = 1.0 - br.w;
          for (int c = 0; c < r0; ++c) v += a[c] * (wl * lo[c] + br.w * hi[c]);
        } else {
          for (int c = 0; c < r0; ++c) v += a[c] * lo[c];
        }
        a[0] = v;
      }
      out(p) += a[0];
    }
  }
}

}  // namespace lsp::planner
