#include "common/tt/tensor_train.hpp"

#include "common/tt/slice_product.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/QR>
#include <Eigen/SVD>

namespace lsp::tt {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// The right unfolding (r0 x n r1, column i r1 + b) of a core stored as its left unfolding.
MatrixXd to_right_unfolding(const MatrixXd& left, int r0, int n, int r1) {
  MatrixXd m(r0, static_cast<Index>(n) * r1);
  for (int i = 0; i < n; ++i) m.middleCols(static_cast<Index>(i) * r1, r1) = left.middleRows(static_cast<Index>(i) * r0, r0);
  return m;
}

MatrixXd from_right_unfolding(const MatrixXd& right, int r0, int n, int r1) {
  MatrixXd m(static_cast<Index>(r0) * n, r1);
  for (int i = 0; i < n; ++i) m.middleRows(static_cast<Index>(i) * r0, r0) = right.middleCols(static_cast<Index>(i) * r1, r1);
  return m;
}

// Replace every slice S_i of a core by S_i * m (m: r1 x r1').
MatrixXd times_right(const MatrixXd& left, const MatrixXd& m) {
  MatrixXd out(left.rows(), m.cols());
  out.noalias() = left * m;  // slices are row blocks, so one product does all of them
  return out;
}

// Replace every slice S_i of a core by m * S_i (m: r0' x r0).
MatrixXd times_left(const MatrixXd& left, int r0, int n, const MatrixXd& m) {
  const Index r1 = left.cols();
  MatrixXd out(m.rows() * n, r1);
  for (int i = 0; i < n; ++i) out.middleRows(i * m.rows(), m.rows()).noalias() = m * left.middleRows(static_cast<Index>(i) * r0, r0);
  return out;
}

// Points per OpenMP chunk: large enough to amortise scheduling, small enough to balance two cores.
constexpr Index kPointChunk = 256;

}  // namespace

TensorTrain::TensorTrain(std::vector<MatrixXd> cores, std::vector<int> sizes) : cores_(std::move(cores)), sizes_(std::move(sizes)) {
  if (cores_.size() != sizes_.size() || cores_.empty())
    throw std::invalid_argument("TensorTrain: " + std::to_string(cores_.size()) + " cores for " + std::to_string(sizes_.size()) + " sizes (need equal, >= 1)");
  Index r_prev = 1;
  for (std::size_t k = 0; k < cores_.size(); ++k) {
    if (sizes_[k] < 1) throw std::invalid_argument("TensorTrain: size of dimension " + std::to_string(k) + " is " + std::to_string(sizes_[k]) + ", need >= 1");
    const Index r_next = cores_[k].cols();
    if (cores_[k].rows() != r_prev * sizes_[k] || r_next < 1)
      throw std::invalid_argument("TensorTrain: core " + std::to_string(k) + " is " + std::to_string(cores_[k].rows()) + "x" + std::to_string(r_next) +
                                  ", expected " + std::to_string(r_prev * sizes_[k]) + "x r with r >= 1");
    r_prev = r_next;
  }
  if (r_prev != 1) throw std::invalid_argument("TensorTrain: last core has rank " + std::to_string(r_prev) + ", expected 1");
  refresh_slices();
}

void TensorTrain::refresh_slices() {
  slices_.resize(cores_.size());
  for (std::size_t k = 0; k < cores_.size(); ++k) {
    const int r0 = rank(static_cast<int>(k)), r1 = rank(static_cast<int>(k) + 1), n = sizes_[k];
    std::vector<double>& out = slices_[k];
    out.resize(static_cast<std::size_t>(r0) * n * r1);
    for (int i = 0; i < n; ++i)
      for (int a = 0; a < r0; ++a)
        for (int b = 0; b < r1; ++b) out[(static_cast<std::size_t>(i) * r0 + a) * r1 + b] = cores_[k](static_cast<Index>(i) * r0 + a, b);
  }
}

TensorTrain TensorTrain::rank_one(const std::vector<Eigen::VectorXd>& factors) {
  std::vector<MatrixXd> cores;
  std::vector<int> sizes;
  for (const auto& f : factors) {
    cores.emplace_back(f);
    sizes.push_back(static_cast<int>(f.size()));
  }
  return TensorTrain(std::move(cores), std::move(sizes));
}

TensorTrain TensorTrain::constant(const std::vector<int>& sizes, double value) {
  std::vector<Eigen::VectorXd> f;
  for (std::size_t k = 0; k < sizes.size(); ++k) f.push_back(Eigen::VectorXd::Constant(sizes[k], k == 0 ? value : 1.0));
  return rank_one(f);
}

int TensorTrain::rank(int k) const {
  if (k <= 0 || k >= dims()) return 1;
  return static_cast<int>(cores_[k - 1].cols());
}

std::vector<int> TensorTrain::ranks() const {
  std::vector<int> r(dims() + 1);
  for (int k = 0; k <= dims(); ++k) r[k] = rank(k);
  return r;
}

int TensorTrain::max_rank() const {
  int m = 1;
  for (int k = 0; k <= dims(); ++k) m = std::max(m, rank(k));
  return m;
}

long TensorTrain::parameters() const {
  long p = 0;
  for (const auto& c : cores_) p += static_cast<long>(c.size());
  return p;
}

double TensorTrain::at(const int* idx) const {
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Ones(1);
  for (int k = 0; k < dims(); ++k) {
    if (idx[k] < 0 || idx[k] >= sizes_[k]) throw std::out_of_range("TensorTrain::at: index " + std::to_string(idx[k]) + " out of range in dimension " + std::to_string(k));
    v = v * slice(k, idx[k]);
  }
  return v(0);
}

Eigen::VectorXd TensorTrain::eval(const IndexBatch& idx) const {
  if (idx.cols() != dims()) throw std::invalid_argument("TensorTrain::eval: index batch has " + std::to_string(idx.cols()) + " columns, expected " + std::to_string(dims()));
  for (Index p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < dims(); ++k)
      if (idx(p, k) < 0 || idx(p, k) >= sizes_[k])
        throw std::out_of_range("TensorTrain::eval: index " + std::to_string(idx(p, k)) + " out of range [0, " + std::to_string(sizes_[k]) + ") in dimension " + std::to_string(k));
  const Index n = idx.rows();
  Eigen::VectorXd out(n);
  const int rmax = max_rank();
  // A team only for batches that fill more than one chunk: a policy asking for one point per control
  // period would otherwise wake (and, on a busy machine, wait for) every thread on each call.
#pragma omp parallel if (n > kPointChunk)
  {
    std::vector<double> a(rmax), b(rmax);
#pragma omp for schedule(static, kPointChunk)
    for (Index p = 0; p < n; ++p) {
      a[0] = 1.0;
      for (int k = 0; k < dims(); ++k) {
        const int r0 = rank(k), r1 = rank(k + 1);
        times_slice(a.data(), slices_[k].data() + static_cast<Index>(idx(p, k)) * r0 * r1, r0, r1, b.data());
        std::swap(a, b);
      }
      out(p) = a[0];
    }
  }
  return out;
}

namespace {

// Points [begin, end) of x: out(i) = T(x_i), interpolated. partial[k] holds the product of the first k
// mixed slices for point `last` (partial[0] = 1). AVX's four lanes where the CPU has them (chosen when
// the program loads), without FMA: each lane does the default build's multiply-then-add, so every
// machine computes the same bits.
__attribute__((target_clones("avx2", "default"))) void eval_points(const std::vector<std::vector<double>>& slices, const std::vector<int>& ranks,
                                                                    const Grid& grid, const PointBatch& x, Index begin, Index end, int rmax,
                                                                    double* partial, Index& last, Eigen::VectorXd& out) {
  const int d = static_cast<int>(x.cols());
  for (Index i = begin; i < end; ++i) {
    int shared = 0;
    if (i == last + 1)
      while (shared < d && x(i, shared) == x(i - 1, shared)) ++shared;
    last = i;
    for (int k = shared; k < d; ++k) {
      const int r0 = ranks[k], r1 = ranks[k + 1];
      const double* a = partial + static_cast<Index>(k) * rmax;
      double* b = partial + static_cast<Index>(k + 1) * rmax;
      const Bracket br = grid.axis(k).bracket(x(i, k));
      const double* lo = slices[k].data() + static_cast<Index>(br.lo) * r0 * r1;
      if (br.w > 0.0)
        times_mixed_slice(a, lo, lo + static_cast<Index>(r0) * r1, br.w, r0, r1, b);
      else
        times_slice(a, lo, r0, r1, b);
    }
    out(i) = partial[static_cast<std::size_t>(d) * rmax];
  }
}

}  // namespace

Eigen::VectorXd TensorTrain::eval(const Grid& grid, const PointBatch& x) const {
  if (grid.dims() != dims() || grid.sizes() != sizes_) throw std::invalid_argument("TensorTrain::eval: grid does not match the TT's dimensions");
  if (x.cols() != dims()) throw std::invalid_argument("TensorTrain::eval: point batch has " + std::to_string(x.cols()) + " columns, expected " + std::to_string(dims()));
  const Index n = x.rows();
  const int d = dims();
  Eigen::VectorXd out(n);
  const int rmax = max_rank();
  // A point whose leading coordinates equal the previous point's starts from the partial product that
  // point left: a lookahead's candidate next states share the pose a separated pusher does not move,
  // a cross's fibres all but one coordinate. The arithmetic per point is the same, so the values are
  // too, bit for bit. (Sorting the points first to share more cost more than it saved at the ranks
  // value functions have.)
  // A team only for batches that fill more than one chunk: a policy asking for one point per control
  // period would otherwise wake (and, on a busy machine, wait for) every thread on each call.
  const Index chunks = (n + kPointChunk - 1) / kPointChunk;
  const std::vector<int> ranks = this->ranks();
#pragma omp parallel if (n > kPointChunk)
  {
    std::vector<double> partial(static_cast<std::size_t>(d + 1) * rmax);
    partial[0] = 1.0;
    Index last = -2;
#pragma omp for schedule(static, 1)
    for (Index c = 0; c < chunks; ++c)
      eval_points(slices_, ranks, grid, x, c * kPointChunk, std::min(n, (c + 1) * kPointChunk), rmax, partial.data(), last, out);
  }
  return out;
}

double TensorTrain::sum() const {
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Ones(1);
  for (int k = 0; k < dims(); ++k) {
    MatrixXd s = MatrixXd::Zero(rank(k), rank(k + 1));
    for (int i = 0; i < sizes_[k]; ++i) s += slice(k, i);
    v = v * s;
  }
  return v(0);
}

double TensorTrain::dot(const TensorTrain& other) const {
  if (other.sizes_ != sizes_) throw std::invalid_argument("TensorTrain::dot: sizes differ");
  MatrixXd m = MatrixXd::Ones(1, 1);
  for (int k = 0; k < dims(); ++k) {
    MatrixXd next = MatrixXd::Zero(rank(k + 1), other.rank(k + 1));
    for (int i = 0; i < sizes_[k]; ++i) next.noalias() += slice(k, i).transpose() * (m * other.slice(k, i));
    m = std::move(next);
  }
  return m(0, 0);
}

double TensorTrain::norm() const {
  // Orthogonalising a copy is more accurate than sqrt(<T,T>), which loses half the digits near 0.
  TensorTrain t = *this;
  t.orthogonalize_left();
  return t.cores_.back().norm();
}

TensorTrain& TensorTrain::operator*=(double s) {
  cores_.back() *= s;
  for (double& v : slices_.back()) v *= s;
  return *this;
}

TensorTrain operator+(const TensorTrain& a, const TensorTrain& b) {
  if (a.sizes_ != b.sizes_) throw std::invalid_argument("TensorTrain +: sizes differ");
  const int d = a.dims();
  std::vector<MatrixXd> cores(d);
  if (d == 1) {
    cores[0] = a.cores_[0] + b.cores_[0];
    return TensorTrain(std::move(cores), a.sizes_);
  }
  for (int k = 0; k < d; ++k) {
    const int n = a.sizes_[k];
    const int ra0 = a.rank(k), ra1 = a.rank(k + 1), rb0 = b.rank(k), rb1 = b.rank(k + 1);
    const int r0 = (k == 0) ? 1 : ra0 + rb0;
    const int r1 = (k == d - 1) ? 1 : ra1 + rb1;
    MatrixXd c = MatrixXd::Zero(static_cast<Index>(r0) * n, r1);
    for (int i = 0; i < n; ++i) {
      auto s = c.middleRows(static_cast<Index>(i) * r0, r0);
      if (k == 0) {
        s.leftCols(ra1) = a.slice(k, i);
        s.rightCols(rb1) = b.slice(k, i);
      } else if (k == d - 1) {
        s.topRows(ra0) = a.slice(k, i);
        s.bottomRows(rb0) = b.slice(k, i);
      } else {
        s.topLeftCorner(ra0, ra1) = a.slice(k, i);
        s.bottomRightCorner(rb0, rb1) = b.slice(k, i);
      }
    }
    cores[k] = std::move(c);
  }
  return TensorTrain(std::move(cores), a.sizes_);
}

TensorTrain operator-(const TensorTrain& a, const TensorTrain& b) { return a + (-1.0) * b; }

void TensorTrain::orthogonalize_left() {
  for (int k = 0; k + 1 < dims(); ++k) {
    const MatrixXd& c = cores_[k];
    Eigen::HouseholderQR<MatrixXd> qr(c);
    const Index r = std::min(c.rows(), c.cols());
    MatrixXd q = qr.householderQ() * MatrixXd::Identity(c.rows(), r);
    MatrixXd rr = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
    cores_[k + 1] = times_left(cores_[k + 1], rank(k + 1), sizes_[k + 1], rr);
    cores_[k] = std::move(q);
  }
  refresh_slices();
}

void TensorTrain::orthogonalize_right() {
  for (int k = dims() - 1; k > 0; --k) {
    const int r0 = rank(k), r1 = rank(k + 1), n = sizes_[k];
    // M = L Q with orthonormal rows of Q, from the QR of M^T.
    const MatrixXd mt = to_right_unfolding(cores_[k], r0, n, r1).transpose();
    Eigen::HouseholderQR<MatrixXd> qr(mt);
    const Index r = std::min(mt.rows(), mt.cols());
    MatrixXd q = qr.householderQ() * MatrixXd::Identity(mt.rows(), r);
    MatrixXd l = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
    cores_[k - 1] = times_right(cores_[k - 1], l.transpose());
    cores_[k] = from_right_unfolding(q.transpose(), static_cast<int>(r), n, r1);
  }
  refresh_slices();
}

void TensorTrain::round(double rel_tol, int max_rank) {
  if (!(rel_tol >= 0)) throw std::invalid_argument("TensorTrain::round: rel_tol must be >= 0");
  if (max_rank < 1) throw std::invalid_argument("TensorTrain::round: max_rank must be >= 1");
  if (dims() == 1) return;
  orthogonalize_left();
  const double total = cores_.back().norm();
  // Each of the d-1 truncations may discard delta^2, so the total error is at most rel_tol * ||T||.
  const double delta = rel_tol * total / std::sqrt(static_cast<double>(dims() - 1));
  for (int k = dims() - 1; k > 0; --k) {
    const int r0 = rank(k), r1 = rank(k + 1), n = sizes_[k];
    const MatrixXd m = to_right_unfolding(cores_[k], r0, n, r1);
    Eigen::BDCSVD<MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    int keep = static_cast<int>(s.size());
    double tail = 0.0;
    while (keep > 1 && tail + s(keep - 1) * s(keep - 1) <= delta * delta) {
      tail += s(keep - 1) * s(keep - 1);
      --keep;
    }
    keep = std::min(keep, max_rank);
    const MatrixXd us = svd.matrixU().leftCols(keep) * s.head(keep).asDiagonal();
    cores_[k] = from_right_unfolding(svd.matrixV().leftCols(keep).transpose(), keep, n, r1);
    cores_[k - 1] = times_right(cores_[k - 1], us);
  }
  refresh_slices();
}

std::vector<double> TensorTrain::full() const {
  long total = 1;
  for (int n : sizes_) total *= n;
  std::vector<double> out(total);
  std::vector<int> idx(dims(), 0);
  for (long flat = 0; flat < total; ++flat) {
    out[flat] = at(idx);
    for (int k = dims() - 1; k >= 0; --k) {
      if (++idx[k] < sizes_[k]) break;
      idx[k] = 0;
    }
  }
  return out;
}

}  // namespace lsp::tt
