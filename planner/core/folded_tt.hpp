#pragma once
// FoldedTt: a TensorTrain value function evaluated on a batch whose constant columns are contracted
// once. The planner's skill states often fix coordinates for the whole population (a push's contact
// face and gap, a grasp's height and tilt), so only the cores of the varying columns are walked per
// point: same values as TensorTrain::eval(grid, x) up to round-off (the products are reassociated).

#include <vector>

#include <Eigen/Core>

#include "common/tt/grid.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::planner {

class FoldedTt {
 public:
  /// out += tt(x) row by row (multilinear interpolation, as TensorTrain::eval). The contraction of
  /// the constant columns is kept and rebuilt only when the tensor, the set of constant columns or
  /// their values change (CEM populations keep them from one generation to the next).
  /// Not thread-safe on one object: one per workspace.
  void add_eval(const tt::TensorTrain& tt, const tt::Grid& grid, const tt::PointBatch& x, Eigen::Ref<Eigen::VectorXd> out);

 private:
  void build(const tt::TensorTrain& tt, const tt::Grid& grid, const tt::PointBatch& x);

  const tt::TensorTrain* tt_ = nullptr;
  /// Per column: constant over the batch, and its value.
  std::vector<char> constant_;
  std::vector<double> values_;
  /// The reduced chain: one core per varying column, ranks r0_[j] x r1_[j] (r0_[0] = r1_.back() = 1),
  /// slices_[j] holds its n slices row-major, the fixed neighbours multiplied in.
  std::vector<int> cols_, r0_, r1_;
  std::vector<std::vector<double>> slices_;
  /// The value when every column is constant.
  double scalar_ = 0.0;
  int rmax_ = 1;
  /// The few-valued last column: its distinct values, each row's index among them, and the merged
  /// slices of the core before it ((node, value) -> r0 vector). Rebuilt per call (cheap by design).
  static constexpr int kMaxMergedValues = 16;
  std::vector<double> distinct_;
  std::vector<int> which_;
  std::vector<double> merged_;
};

}  // namespace lsp::planner
