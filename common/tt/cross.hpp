#pragma once
// TT-cross: builds a TensorTrain from a batched black-box function on an integer grid by alternating
// one-site cross interpolation, rank-adaptive, stopped by the error on held-out random grid points.
//
// The scheme, and why (chosen by measurement with `lsp-bench tt`, d = 10, n = 50, tol 1e-6, 1 thread):
//  * One-site sweeps. Core k's fibre f(I_{k-1} x [n_k] x J_k) over the current left/right index sets is
//    evaluated in full, as one batch (the next core's points depend on this core's pivots, so a core is
//    the largest batch a sweep allows). Pivots for the next bond are chosen in it by a partial
//    rank-revealing LU with full pivoting (prrLU), stopped when the largest residual is below
//    pivot_tol * eps * max|f|. Inside an evaluated fibre a full pivot search costs no evaluations, so
//    rook search, which saves evaluations on a two-site superblock, has nothing to save here.
//    prrLU rather than maxvol: rank by SVD (sigma_{r+1} <= tol) plus maxvol on U_r, started from the same
//    sticky rows, needed 1.3-1.7x more evaluations at equal or lower accuracy over 6 seeds (its swaps
//    move pivots off the cached fibres), e.g. exp(-|x|) 219k vs 141k on average.
//  * Sticky pivots: a former pivot is kept while its residual is >= 0.5 x the largest one. Plain
//    full pivoting re-picks near-equivalent pivots every sweep and invalidates the cached fibres;
//    sticky pivots cut evaluations 2-2.5x at the same accuracy.
//  * Kick-rank: each index set holds the pivots plus kick_rank extra indices, so the next fibre can
//    reveal a larger rank (a fibre shows at most as much rank as it has columns); a bond whose fibre
//    needs all its indices gets max(kick_rank, kick_growth * rank) extras (high ranks in O(log) sweeps).
//    While the held-out error is >= eps the extras are drawn afresh at random (exploration: a fixed
//    point of the index sets can stall above eps); once below eps they are kept, so the confirming
//    sweeps find every point in the fibre cache and cost almost no evaluations.
//  * Fibres are cached per core with the index sets they were evaluated on; a new fibre copies the
//    entries whose left and right multi-indices it shares with the cached one (matched by a linear scan
//    over at most rmax + kicks rows) and evaluates only the rest. No hash map: for a cheap integrand a
//    hash lookup per point costs about as much as the integrand.
//  * Stopping: test_points random grid points are evaluated once (counted); the top-|f| ones seed the
//    first right pivots and leave the held-out set. Stop after converged_sweeps consecutive sweeps with
//    held-out error < eps and unchanged ranks (equal to the last sweep's, or to the last sweep's in the
//    same direction: the two directions can reveal a bond's rank differently and then alternate).
//  * Versus two-site TCI with prrLU + rook search (the public C++ library of REFERENCE.md), seed 0
//    (20 seeds: range): evaluations 1/(1+|x|^2) 53,550 (44-59k) vs 112,935; exp(-|x|) 153,700
//    (119-161k) vs 283,701; Ackley 135,250 (125-152k) vs 303,278; sin(sum x) 7,800 vs 9,335; max rel.
//    error on 10,000 random points <= 6.2e-7 vs <= 3.9e-6; 5-12x less time (1 thread, machine at load
//    6 on 2 cores). Two-site search pays a rook step per pivot; a one-site fibre yields a whole core.
// A "sweep" is one pass over all cores in one direction; directions alternate (left-to-right first).

#include "common/base/config_fields.hpp"
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "common/tt/grid.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::tt {

/// Batched black box: values(p) = f(idx.row(p)) for each row of idx (N x d, row-major, 0 <= idx(p, k) < n_k).
using BatchFunction = std::function<void(const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> values)>;

struct CrossStats {
  /// Points passed to the black box, held-out points included.
  long evaluations = 0;
  /// Sweeps done (passes over all cores).
  int sweeps = 0;
  /// TT ranks r_0..r_d of the result.
  std::vector<int> ranks;
  /// Relative error on the held-out points of the returned TT (max abs error / max |f| seen).
  double error_estimate = 0.0;
  /// Whether the stopping rule was met (false: max_sweeps reached).
  bool converged = false;
  /// Wall-clock time of the whole cross.
  double seconds = 0.0;
};

struct CrossOptions {
  /// Largest TT rank of the result; >= 1.
  int rmax = 100;
  /// Target relative error: max |f - tt| on the held-out points / max |f| over all evaluated points; > 0.
  double eps = 1e-6;
  /// Pivot search tolerance as a fraction of eps (prrLU stops at residual < pivot_tol * eps * max|f|); in (0, 1].
  double pivot_tol = 0.1;
  /// Give up after this many sweeps (one sweep = one pass over all cores); >= 1.
  int max_sweeps = 30;
  /// Stop after this many consecutive sweeps with estimated error < eps and unchanged ranks; >= 1.
  int converged_sweeps = 2;
  /// Number of random grid points evaluated once (counted); initial_rank of them seed the pivots, the rest
  /// are the held-out set of the error estimate; > initial_rank.
  int test_points = 1000;
  /// Extra pivots per bond and sweep beyond the revealed rank (rank growth and margin); >= 1.
  int kick_rank = 2;
  /// When a bond's fibre needs all its indices (rank possibly larger), add max(kick_rank, kick_growth * rank)
  /// extra pivots instead, so high ranks are reached in O(log rank) sweeps; in [0, 4], 0 = fixed kick.
  double kick_growth = 0.25;
  /// Number of starting right pivots per bond, taken from the held-out points with the largest |f|; >= 1.
  int initial_rank = 1;
  /// Seed of every random choice (held-out points, kick pivots): the same seed gives a bit-identical TT.
  std::uint64_t seed = 0;
  /// f may be called concurrently from OpenMP threads on disjoint sub-batches (it must then be thread-safe).
  bool parallel_black_box = false;
  /// Smallest sub-batch per thread when parallel_black_box; >= 1 points.
  int min_parallel_batch = 1024;
  /// Called after every sweep with the statistics so far (optional, e.g. for progress logging).
  std::function<void(const CrossStats&)> on_sweep;
};


/// Pivot multi-index sets, reusable to warm-start the cross of a similar function on the same grid.
/// CrossOptions' numeric fields and their ranges (seed, parallel_black_box and on_sweep apart): what
/// cross() checks, and what a trainer writes to and reads from a model's metadata.
const std::vector<ConfigField<CrossOptions>>& cross_option_fields();

struct CrossPivots {
  /// left[k], k = 0..d-2: prefixes (rows) over dimensions 0..k (k + 1 columns). May be empty in a warm start.
  std::vector<IndexBatch> left;
  /// right[k], k = 0..d-2: suffixes (rows) over dimensions k+1..d-1 (d - 1 - k columns).
  std::vector<IndexBatch> right;
};

struct CrossResult {
  TensorTrain tt;
  CrossStats stats;
  CrossPivots pivots;
};

/// Cross interpolation of f on the grid sizes[0] x ... x sizes[d-1]. warm_start (optional, e.g. the pivots of
/// a previous cross of a similar function on the same sizes) supplies the starting right pivots and, if its
/// `left` is not empty, left pivots the first sweep prefers; it typically saves a third of the evaluations.
/// Throws std::invalid_argument on bad options, sizes or warm-start pivots (message names the field).
CrossResult cross(const std::vector<int>& sizes, const BatchFunction& f, const CrossOptions& options = {},
                  const CrossPivots* warm_start = nullptr);

}  // namespace lsp::tt
