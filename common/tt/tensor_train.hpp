#pragma once
// TensorTrain: a d-way tensor as a chain of 3-way cores G_k of shape (r_{k-1}, n_k, r_k), r_0 = r_d = 1.
// T(i_1..i_d) = G_1[:, i_1, :] ... G_d[:, i_d, :]. A small value type: copy it, scale it, add it.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "common/tt/grid.hpp"

namespace lsp::tt {

class TensorTrain {
 public:
  TensorTrain() = default;
  /// cores[k] is the left unfolding of G_k: a (r_{k-1} n_k) x r_k matrix whose row a + r_{k-1} i holds
  /// G_k[a, i, :] (so slice i is the contiguous row block [i r_{k-1}, (i+1) r_{k-1})).
  /// Throws std::invalid_argument when the shapes do not chain or sizes[k] < 1.
  TensorTrain(std::vector<Eigen::MatrixXd> cores, std::vector<int> sizes);

  /// The tensor with every entry equal to value (rank 1).
  static TensorTrain constant(const std::vector<int>& sizes, double value);
  /// Outer product of the vectors (rank 1): T(i) = prod_k factors[k](i_k).
  static TensorTrain rank_one(const std::vector<Eigen::VectorXd>& factors);

  int dims() const { return static_cast<int>(sizes_.size()); }
  int size(int k) const { return sizes_[k]; }
  const std::vector<int>& sizes() const { return sizes_; }
  /// r_k for k = 0..d (r_0 = r_d = 1).
  int rank(int k) const;
  std::vector<int> ranks() const;
  int max_rank() const;
  /// Number of stored parameters.
  long parameters() const;

  const Eigen::MatrixXd& core(int k) const { return cores_[k]; }
  /// G_k[:, i, :] as an r_{k-1} x r_k block.
  auto slice(int k, int i) const { return cores_[k].middleRows(static_cast<Eigen::Index>(i) * rank(k), rank(k)); }

  /// One entry (idx has d elements).
  double at(const int* idx) const;
  double at(const std::vector<int>& idx) const { return at(idx.data()); }
  /// Entries at N multi-indices (N x d). OpenMP-parallel over blocks of points.
  Eigen::VectorXd eval(const IndexBatch& idx) const;
  /// Values at N continuous points (N x d): multilinear interpolation of core slices between the
  /// neighbouring nodes of each continuous axis, exact nodes on categorical axes, clamped outside.
  Eigen::VectorXd eval(const Grid& grid, const PointBatch& x) const;

  /// Sum of all entries.
  double sum() const;
  /// Frobenius inner product <this, other> (same sizes).
  double dot(const TensorTrain& other) const;
  /// Frobenius norm.
  double norm() const;

  TensorTrain& operator*=(double s);
  friend TensorTrain operator*(double s, TensorTrain t) { return t *= s; }
  /// Sum of two TTs of the same sizes; ranks add (round afterwards to compress).
  friend TensorTrain operator+(const TensorTrain& a, const TensorTrain& b);
  friend TensorTrain operator-(const TensorTrain& a, const TensorTrain& b);

  /// Make cores 0..d-2 left-orthonormal (the norm moves into the last core).
  void orthogonalize_left();
  /// Make cores 1..d-1 right-orthonormal (the norm moves into the first core).
  void orthogonalize_right();
  /// SVD rounding: the result R satisfies ||R - T||_F <= rel_tol ||T||_F (when max_rank does not bind).
  void round(double rel_tol, int max_rank = std::numeric_limits<int>::max());

  /// All entries in C order (last index fastest). Only for small tensors (tests).
  std::vector<double> full() const;

 private:
  // Rebuilds slices_ after any change of cores_.
  void refresh_slices();

  std::vector<Eigen::MatrixXd> cores_;
  std::vector<int> sizes_;
  // The cores again, each slice as a contiguous row-major r_{k-1} x r_k block: evaluation walks a
  // slice row by row (an axpy per row), which vectorises, where Eigen's dynamic-size vector-matrix
  // product costs more in dispatch than in arithmetic at the small ranks value functions have.
  std::vector<std::vector<double>> slices_;
};

}  // namespace lsp::tt
