#pragma once
// TT optimisation: conditioning a TT on some of its dimensions, deterministic top-k beam search for
// its largest entries, and prioritised sampling of multi-indices (what TTPI policies and TTGO need).

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "common/tt/grid.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::tt {

/// Row-major matrix of doubles: one row per point, contiguous.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---------------------------------------------------------------------------------------------
// Conditioning
// ---------------------------------------------------------------------------------------------

/// A TT with some dimensions fixed: the tensor over the remaining (free) dimensions, in their
/// original order, with the grid of those dimensions.
struct ConditionedTT {
  TensorTrain tt;
  Grid grid;
  /// free_dims[j] = dimension of the original TT that dimension j of `tt` is.
  std::vector<int> free_dims;
};

/// Fixes dimension dims[j] to values[j] (continuous axes: linear interpolation between the
/// neighbouring nodes, clamped to [lo, hi]; categorical axes: the nearest value), exactly as
/// TensorTrain::eval(grid, x) does. At least one dimension must stay free; dims are distinct.
/// Throws std::invalid_argument on a grid that does not match the TT, a bad dimension or a
/// non-finite value.
ConditionedTT condition(const TensorTrain& t, const Grid& grid, const std::vector<int>& dims, const std::vector<double>& values);

/// N partial contractions of the first `dims` cores: left.row(p) = G_1(x_p1) ... G_m(x_pm), a
/// 1 x r_m row vector, so that T(x_p, i_{m+1}..i_d) = left.row(p) G_{m+1}[i_{m+1}] ... G_d[i_d].
struct PrefixContraction {
  /// m: number of leading dimensions fixed, in [0, d].
  int dims = 0;
  /// N x r_m.
  RowMatrix left;
  int points() const { return static_cast<int>(left.rows()); }
};

/// Conditions the first m = x.cols() dimensions on the N rows of x (continuous values interpolated,
/// categorical nearest, clamped, as TensorTrain::eval). `grid` has at least m axes whose sizes match
/// the TT's first m sizes (the state grid or the full grid). OpenMP-parallel over points.
PrefixContraction condition_prefix(const TensorTrain& t, const Grid& grid, const PointBatch& x);
/// Conditions the first m = idx.cols() dimensions on the node indices in the N rows of idx.
PrefixContraction condition_prefix(const TensorTrain& t, const IndexBatch& idx);
/// The empty prefix (m = 0) repeated for `points` points: every row is [1].
PrefixContraction no_prefix(int points = 1);

// ---------------------------------------------------------------------------------------------
// Deterministic top-k beam search
// ---------------------------------------------------------------------------------------------

struct TopKConfig {
  /// Beam width: prefixes kept per point after every dimension, and candidates returned; [1, 1e6].
  int k = 10;
  /// Verify before the search that the searched cores are right-orthonormal (the ranking is only
  /// meaningful then). Costs O(sum_k n_k r_{k-1}^2 r_k) once per call; turn off in hot loops over a
  /// model already checked (e.g. by prepare_for_top_k or right_orthonormality_error).
  bool check_orthonormal = true;
  /// Largest |sum_i G_k[i] G_k[i]^T - I| entry the check accepts; (0, 1).
  double orthonormal_tol = 1e-8;
};

/// Per point, the best multi-indices over the free dimensions found by the beam, best first.
struct TopKResult {
  /// Candidates per point: min(config k, number of free multi-indices).
  int k = 0;
  /// (N k) x f: rows [p k, (p + 1) k) are the candidates of point p, by decreasing exact value.
  IndexBatch candidates;
  /// N x k: values(p, j) = exact TT entry of candidate j of point p (at the prefix of point p).
  RowMatrix values;
  /// N x f: the best candidate of each point (= candidates row p k).
  IndexBatch best;
  /// N: its value.
  Eigen::VectorXd best_value;
};

/// Beam search over dimensions m..d-1 (m = prefix.dims < d) for the largest entries of
/// T(prefix_p, ·), for every point p. At dimension j < d-1 the k prefixes with the largest 2-norm of
/// the partial contraction v = left_p G_{m+1}[i_{m+1}] ... G_j[i_j] are kept: since cores j+1..d-1
/// are right-orthonormal (precondition, checked unless config says otherwise), ||v|| equals the
/// Frobenius norm of the remaining slice T(prefix_p, i_{m+1}..i_j, :). At the last dimension
/// candidates are ranked by their (signed) exact value. Shift a model positive first
/// (prepare_for_top_k) so that large slices mean large entries. Ties go to the lower beam position,
/// then the lower index, so results are deterministic. OpenMP-parallel over points.
TopKResult top_k_beam(const TensorTrain& model, const PrefixContraction& prefix, const TopKConfig& config = {});

/// Beam top-k over all dimensions of an unconditioned TT (one point): right-orthogonalises a copy, so
/// no precondition; returns exact entries. The same caveat on signs: shift first when T has entries
/// of both signs whose magnitudes compete. With k >= the number of entries the result is exact.
TopKResult top_k(const TensorTrain& t, const TopKConfig& config = {});

/// Largest |sum_i G_k[i] G_k[i]^T - I| over the cores k = first..d-1 (0 when there are none).
double right_orthonormality_error(const TensorTrain& t, int first);

/// Extreme entries found by beam search: real entries of T, so min >= the true minimum and
/// max <= the true maximum (equal when the beam finds them).
struct EntryRange {
  double min = 0.0;
  std::vector<int> argmin;
  double max = 0.0;
  std::vector<int> argmax;
};

/// Estimates min and max as TTGO does: the entry of largest magnitude first, then the opposite
/// extreme of T minus that entry (a one-signed tensor, where norm ranking is reliable).
EntryRange estimate_range(const TensorTrain& t, int beam_width = 32);

/// A shift s making T + s positive: -(estimated min) + margin (estimated max - min); margin in
/// [0, 1e6] (the ranking contrast falls as the margin grows; 0.1 keeps entries away from 0).
double positive_shift(const TensorTrain& t, double margin = 0.1, int beam_width = 32);

/// The TTPI policy model: T + shift (a rank-1 constant added), right-orthogonalised so that
/// top_k_beam may rank prefixes by norm. shift must be finite.
TensorTrain prepare_for_top_k(const TensorTrain& t, double shift);

// ---------------------------------------------------------------------------------------------
// Prioritised sampling
// ---------------------------------------------------------------------------------------------

struct SampleConfig {
  /// Priority in [0, 1). 0: multi-indices are drawn with probability proportional to the entries
  /// (exact). alpha > 0: each dimension is drawn from its conditional marginal raised to the power
  /// 1 / (1 - alpha), so alpha -> 1 approaches the greedy argmax of the marginals (the argmax of T for
  /// rank-1 tensors and well-separated peaks).
  double alpha = 0.0;
  /// A conditional marginal below -negative_tol * (largest marginal) means the TT is not
  /// nonnegative (an error); smaller negatives are round-off and count as 0. [0, 1).
  double negative_tol = 1e-9;
};

/// Draws `per_point` multi-indices over dimensions m..d-1 from T(prefix_p, ·) for every point p of
/// the prefix (the TT must be nonnegative there). Returns (N per_point) x (d - m) indices; rows
/// [p per_point, (p + 1) per_point) belong to point p. Consumes exactly N per_point draws of rng, and
/// the result does not depend on the number of threads. Throws std::invalid_argument for alpha
/// outside [0, 1), per_point < 0, m = d, or a negative (or all-zero) conditional marginal.
IndexBatch sample_prioritized(const TensorTrain& t, const PrefixContraction& prefix, int per_point, const SampleConfig& config,
                              std::mt19937_64& rng);

/// n multi-indices (n x d) from an unconditioned nonnegative TT.
IndexBatch sample_prioritized(const TensorTrain& t, int n, const SampleConfig& config, std::mt19937_64& rng);

}  // namespace lsp::tt
