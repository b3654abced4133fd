#include "common/tt/optimize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lsp::tt {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Samples per OpenMP chunk: each costs two small vector-matrix products per dimension.
constexpr Index kSampleChunk = 16;

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

void check_grid_prefix(const TensorTrain& t, const Grid& grid, int count, const char* who) {
  if (grid.dims() < count)
    throw std::invalid_argument(std::string(who) + ": grid has " + std::to_string(grid.dims()) + " dimensions, need at least " + std::to_string(count));
  for (int k = 0; k < count; ++k)
    if (grid.axis(k).size() != t.size(k))
      throw std::invalid_argument(std::string(who) + ": grid axis " + std::to_string(k) + " ('" + grid.axis(k).name() + "') has " +
                                  std::to_string(grid.axis(k).size()) + " nodes, the TT has " + std::to_string(t.size(k)));
}

// G_k at a bracket: (1 - w) G_k[lo] + w G_k[lo + 1], the slice TensorTrain::eval interpolates.
MatrixXd interpolated_slice(const TensorTrain& t, int k, const Bracket& b) {
  MatrixXd s = t.slice(k, b.lo);
  if (b.w > 0.0) s = (1.0 - b.w) * s + b.w * t.slice(k, b.lo + 1);
  return s;
}

// [G_k[0] ... G_k[n-1]]: r_{k-1} x (n r_k), so that one product v H gives v G_k[i] for every i.
MatrixXd horizontal_unfolding(const TensorTrain& t, int k) {
  const int r0 = t.rank(k), r1 = t.rank(k + 1), n = t.size(k);
  MatrixXd h(r0, static_cast<Index>(n) * r1);
  for (int i = 0; i < n; ++i) h.middleCols(static_cast<Index>(i) * r1, r1) = t.slice(k, i);
  return h;
}

// Eigen's matrix product packs its operands into buffers of about (depth x rows) and (depth x
// cols); above EIGEN_STACK_ALLOCATION_LIMIT (128 KiB) those come from the heap on every call. Cutting
// the product into panels of at most kPanel^2 doubles (72 KiB) keeps them on the stack, so prefix
// conditioning and beam search allocate nothing per point, at no measurable cost in speed.
constexpr Index kPanel = 96;

// out = a b, computed panel by panel.
void product_in_panels(const Eigen::Ref<const RowMatrix>& a, const Eigen::Ref<const MatrixXd>& b, Eigen::Ref<RowMatrix> out) {
  const Index rows = a.rows(), depth = a.cols(), cols = b.cols();
  for (Index i0 = 0; i0 < rows; i0 += kPanel) {
    const Index ih = std::min(kPanel, rows - i0);
    for (Index j0 = 0; j0 < cols; j0 += kPanel) {
      const Index jw = std::min(kPanel, cols - j0);
      auto o = out.block(i0, j0, ih, jw);
      for (Index k0 = 0; k0 < depth; k0 += kPanel) {
        const Index kd = std::min(kPanel, depth - k0);
        if (k0 == 0)
          o.noalias() = a.block(i0, k0, ih, kd) * b.block(k0, j0, kd, jw);
        else
          o.noalias() += a.block(i0, k0, ih, kd) * b.block(k0, j0, kd, jw);
      }
    }
  }
}

// A beam candidate: its score and its position b n + i (beam entry b, index i).
struct Scored {
  double score;
  int pos;
};

// A strict total order (score, then position), so the kept set and its order are unique.
inline bool better(const Scored& x, const Scored& y) { return x.score > y.score || (x.score == y.score && x.pos < y.pos); }

void check_top_k_config(const TopKConfig& c, const char* who) {
  if (c.k < 1 || c.k > 1000000) throw std::invalid_argument(std::string(who) + ": TopKConfig::k = " + std::to_string(c.k) + " is outside [1, 1000000]");
  if (!(c.orthonormal_tol > 0.0 && c.orthonormal_tol < 1.0))
    throw std::invalid_argument(std::string(who) + ": TopKConfig::orthonormal_tol = " + num(c.orthonormal_tol) + " is outside (0, 1)");
}

// A small counter-based generator per sample: results do not depend on how samples map to threads.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

inline double uniform01(std::uint64_t& state) { return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Conditioning
// ---------------------------------------------------------------------------------------------

ConditionedTT condition(const TensorTrain& t, const Grid& grid, const std::vector<int>& dims, const std::vector<double>& values) {
  const int d = t.dims();
  if (grid.dims() != d) throw std::invalid_argument("condition: grid has " + std::to_string(grid.dims()) + " dimensions, the TT has " + std::to_string(d));
  check_grid_prefix(t, grid, d, "condition");
  if (dims.size() != values.size())
    throw std::invalid_argument("condition: " + std::to_string(dims.size()) + " dimensions but " + std::to_string(values.size()) + " values");
  std::vector<char> fixed(d, 0);
  std::vector<double> value(d, 0.0);
  for (std::size_t j = 0; j < dims.size(); ++j) {
    const int k = dims[j];
    if (k < 0 || k >= d) throw std::invalid_argument("condition: dimension " + std::to_string(k) + " is outside [0, " + std::to_string(d) + ")");
    if (fixed[k]) throw std::invalid_argument("condition: dimension " + std::to_string(k) + " is fixed twice");
    if (!std::isfinite(values[j])) throw std::invalid_argument("condition: value " + num(values[j]) + " for dimension " + std::to_string(k) + " is not finite");
    fixed[k] = 1;
    value[k] = values[j];
  }
  if (static_cast<int>(dims.size()) == d) throw std::invalid_argument("condition: all " + std::to_string(d) + " dimensions fixed, at least one must stay free (use eval)");

  ConditionedTT out;
  std::vector<MatrixXd> cores;
  std::vector<int> sizes;
  std::vector<Axis> axes;
  // Product of the fixed slices met since the last free core; it is absorbed into the next free
  // core from the left, or (for trailing fixed dimensions) into the last free core from the right.
  MatrixXd carry = MatrixXd::Identity(1, 1);
  bool pending = false;
  for (int k = 0; k < d; ++k) {
    if (fixed[k]) {
      carry = carry * interpolated_slice(t, k, grid.axis(k).bracket(value[k]));
      pending = true;
      continue;
    }
    const int r0 = t.rank(k), n = t.size(k);
    if (pending) {
      MatrixXd c(carry.rows() * n, t.rank(k + 1));
      for (int i = 0; i < n; ++i) c.middleRows(i * carry.rows(), carry.rows()).noalias() = carry * t.core(k).middleRows(static_cast<Index>(i) * r0, r0);
      cores.push_back(std::move(c));
    } else {
      cores.push_back(t.core(k));
    }
    carry = MatrixXd::Identity(t.rank(k + 1), t.rank(k + 1));
    pending = false;
    sizes.push_back(n);
    axes.push_back(grid.axis(k));
    out.free_dims.push_back(k);
  }
  if (pending) cores.back() = cores.back() * carry;  // slices are row blocks: one product does them all
  out.tt = TensorTrain(std::move(cores), std::move(sizes));
  out.grid = Grid(std::move(axes));
  return out;
}

namespace {

// Points per block of the prefix contraction: enough rows per node for the products to run at
// matrix-matrix speed, few enough that the block's buffers stay in cache.
constexpr Index kPrefixBlock = 256;

// left.row(p) = prod_k ((1 - w_pk) G_k[lo_pk] + w_pk G_k[lo_pk + 1]) for k < m, bracket(p, k) giving
// (lo_pk, w_pk). Instead of two vector-matrix products per point and dimension, the points of a block
// that use node i of dimension k are gathered (scaled by their weight) and multiplied by G_k[i] at
// once, then scattered back: the same arithmetic at matrix-matrix speed.
template <class BracketAt>
RowMatrix contract_prefix(const TensorTrain& t, int m, Index npts, const BracketAt& bracket) {
  RowMatrix left(npts, t.rank(m));
  if (npts == 0) return left;
  if (m == 0) {
    left.setOnes();
    return left;
  }
  const int rmax = t.max_rank();
  int nmax = 1;
  for (int k = 0; k < m; ++k) nmax = std::max(nmax, t.size(k));
  const Index nblocks = (npts + kPrefixBlock - 1) / kPrefixBlock;
  // A team only when there is more than one block to share (see TensorTrain::eval).
#pragma omp parallel if (nblocks > 1)
  {
    RowMatrix cur(kPrefixBlock, rmax), next(kPrefixBlock, rmax), gathered(2 * kPrefixBlock, rmax), product(2 * kPrefixBlock, rmax);
    std::vector<int> count(nmax + 1), slot_point(2 * kPrefixBlock);
    std::vector<double> slot_weight(2 * kPrefixBlock);
    std::vector<Bracket> br(kPrefixBlock);
#pragma omp for schedule(dynamic, 1)
    for (Index blk = 0; blk < nblocks; ++blk) {
      const Index p0 = blk * kPrefixBlock;
      const int np = static_cast<int>(std::min(kPrefixBlock, npts - p0));
      cur.topLeftCorner(np, 1).setOnes();
      for (int k = 0; k < m; ++k) {
        const int r0 = t.rank(k), r1 = t.rank(k + 1), n = t.size(k);
        // Counting sort of the (node, point, weight) uses by node.
        std::fill(count.begin(), count.begin() + n + 1, 0);
        for (int q = 0; q < np; ++q) {
          br[q] = bracket(p0 + q, k);
          ++count[br[q].lo + 1];
          if (br[q].w > 0.0) ++count[br[q].lo + 2];
        }
        for (int i = 0; i < n; ++i) count[i + 1] += count[i];
        for (int q = 0; q < np; ++q) {
          const int a = count[br[q].lo]++;
          slot_point[a] = q;
          slot_weight[a] = 1.0 - br[q].w;
          if (br[q].w > 0.0) {
            const int b = count[br[q].lo + 1]++;
            slot_point[b] = q;
            slot_weight[b] = br[q].w;
          }
        }
        // count[i] is now the end of node i's slots (and the start of node i + 1's).
        next.topLeftCorner(np, r1).setZero();
        int start = 0;
        for (int i = 0; i < n; ++i) {
          const int end = count[i], cnt = end - start;
          if (cnt == 0) continue;
          for (int a = start; a < end; ++a) gathered.row(a - start).head(r0) = slot_weight[a] * cur.row(slot_point[a]).head(r0);
          product_in_panels(gathered.topLeftCorner(cnt, r0), t.slice(k, i), product.topLeftCorner(cnt, r1));
          for (int a = start; a < end; ++a) next.row(slot_point[a]).head(r1) += product.row(a - start).head(r1);
          start = end;
        }
        std::swap(cur, next);
      }
      left.middleRows(p0, np) = cur.topLeftCorner(np, t.rank(m));
    }
  }
  return left;
}

}  // namespace

PrefixContraction condition_prefix(const TensorTrain& t, const Grid& grid, const PointBatch& x) {
  const int m = static_cast<int>(x.cols());
  if (m > t.dims()) throw std::invalid_argument("condition_prefix: points have " + std::to_string(m) + " columns, the TT has " + std::to_string(t.dims()) + " dimensions");
  check_grid_prefix(t, grid, m, "condition_prefix");
  if (!x.allFinite()) throw std::invalid_argument("condition_prefix: the point batch holds a non-finite value");
  PrefixContraction out;
  out.dims = m;
  out.left = contract_prefix(t, m, x.rows(), [&](Index p, int k) { return grid.axis(k).bracket(x(p, k)); });
  return out;
}

PrefixContraction condition_prefix(const TensorTrain& t, const IndexBatch& idx) {
  const int m = static_cast<int>(idx.cols());
  if (m > t.dims()) throw std::invalid_argument("condition_prefix: indices have " + std::to_string(m) + " columns, the TT has " + std::to_string(t.dims()) + " dimensions");
  for (Index p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < m; ++k)
      if (idx(p, k) < 0 || idx(p, k) >= t.size(k))
        throw std::invalid_argument("condition_prefix: index " + std::to_string(idx(p, k)) + " of row " + std::to_string(p) + " is outside [0, " +
                                    std::to_string(t.size(k)) + ") in dimension " + std::to_string(k));
  PrefixContraction out;
  out.dims = m;
  out.left = contract_prefix(t, m, idx.rows(), [&](Index p, int k) { return Bracket{idx(p, k), 0.0}; });
  return out;
}

PrefixContraction no_prefix(int points) {
  if (points < 0) throw std::invalid_argument("no_prefix: points = " + std::to_string(points) + " is negative");
  PrefixContraction out;
  out.dims = 0;
  out.left = RowMatrix::Ones(points, 1);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Deterministic top-k beam search
// ---------------------------------------------------------------------------------------------

double right_orthonormality_error(const TensorTrain& t, int first) {
  double err = 0.0;
  for (int k = std::max(first, 0); k < t.dims(); ++k) {
    const MatrixXd h = horizontal_unfolding(t, k);
    MatrixXd g = h * h.transpose();
    g -= MatrixXd::Identity(g.rows(), g.cols());
    err = std::max(err, g.cwiseAbs().maxCoeff());
  }
  return err;
}

TopKResult top_k_beam(const TensorTrain& model, const PrefixContraction& prefix, const TopKConfig& config) {
  check_top_k_config(config, "top_k_beam");
  const int d = model.dims(), m = prefix.dims;
  if (m < 0 || m >= d) throw std::invalid_argument("top_k_beam: prefix fixes " + std::to_string(m) + " dimensions, need [0, " + std::to_string(d) + ") so some stay free");
  if (prefix.left.cols() != model.rank(m))
    throw std::invalid_argument("top_k_beam: prefix vectors have " + std::to_string(prefix.left.cols()) + " columns, the TT's rank r_" + std::to_string(m) + " is " +
                                std::to_string(model.rank(m)));
  if (config.check_orthonormal) {
    const double err = right_orthonormality_error(model, m + 1);
    if (!(err <= config.orthonormal_tol))
      throw std::invalid_argument("top_k_beam: cores " + std::to_string(m + 1) + ".." + std::to_string(d - 1) + " are not right-orthonormal (error " + num(err) +
                                  " > tol " + num(config.orthonormal_tol) + "); prepare the model with prepare_for_top_k");
  }
  const int f = d - m;
  const Index npts = prefix.left.rows();
  // Beam size after each free dimension: grows as the product of sizes until it reaches k.
  std::vector<int> beam(f + 1, 1);
  Index max_w = 0, max_c = 0;
  std::vector<MatrixXd> h(f);
  for (int j = 0; j < f; ++j) {
    const int n = model.size(m + j);
    beam[j + 1] = static_cast<int>(std::min<long long>(config.k, static_cast<long long>(beam[j]) * n));
    max_c = std::max<Index>(max_c, static_cast<Index>(beam[j]) * n);
    max_w = std::max<Index>(max_w, static_cast<Index>(beam[j]) * n * model.rank(m + j + 1));
    h[j] = horizontal_unfolding(model, m + j);
  }
  const int kk = beam[f];
  int max_beam = 1;
  for (int b : beam) max_beam = std::max(max_beam, b);
  const int rmax = model.max_rank();

  TopKResult res;
  res.k = kk;
  res.candidates.resize(npts * kk, f);
  res.values.resize(npts, kk);
  res.best.resize(npts, f);
  res.best_value.resize(npts);

  // Points are searched in blocks: their beams are stacked so that each step is one matrix product
  // (block beams x r) times (r x n r') rather than one small product per point. The block is as
  // large as a ~2 MiB product buffer allows, at most 64 points.
  const Index block = std::max<Index>(1, std::min<Index>(64, (Index{1} << 18) / std::max<Index>(max_w, 1)));
  const Index nblocks = (npts + block - 1) / block;

#pragma omp parallel if (nblocks > 1)
  {
    // Per-thread workspace sized once for the largest step: nothing is allocated per point.
    const std::size_t vsize = static_cast<std::size_t>(block) * max_beam * rmax, psize = static_cast<std::size_t>(block) * max_beam * f;
    std::vector<double> vcur(vsize), vnext(vsize), wbuf(static_cast<std::size_t>(block) * max_w);
    std::vector<Scored> cand(max_c);
    std::vector<int> path(psize), path_next(psize);
#pragma omp for schedule(dynamic, 1)
    for (Index blk = 0; blk < nblocks; ++blk) {
      const Index p0 = blk * block;
      const int np = static_cast<int>(std::min(block, npts - p0));
      const int rm = model.rank(m);
      for (int q = 0; q < np; ++q)
        for (int a = 0; a < rm; ++a) vcur[static_cast<std::size_t>(q) * rm + a] = prefix.left(p0 + q, a);
      for (int j = 0; j < f; ++j) {
        const int r0 = model.rank(m + j), r1 = model.rank(m + j + 1), n = model.size(m + j);
        const int nb = beam[j], keep = beam[j + 1];
        const Index wcols = static_cast<Index>(n) * r1;
        // Row q nb + b of v (and of w) is beam entry b of point q.
        Eigen::Map<const RowMatrix> v(vcur.data(), static_cast<Index>(np) * nb, r0);
        Eigen::Map<RowMatrix> w(wbuf.data(), static_cast<Index>(np) * nb, wcols);
        product_in_panels(v, h[j], w);
        const bool last = (j == f - 1);
        const int nc = nb * n;
        for (int q = 0; q < np; ++q) {
          for (int b = 0; b < nb; ++b)
            for (int i = 0; i < n; ++i) {
              const auto seg = w.row(static_cast<Index>(q) * nb + b).segment(static_cast<Index>(i) * r1, r1);
              double sc = last ? seg(0) : seg.squaredNorm();
              if (std::isnan(sc)) sc = -std::numeric_limits<double>::infinity();
              cand[b * n + i] = {sc, b * n + i};
            }
          if (keep < nc) std::nth_element(cand.begin(), cand.begin() + keep, cand.begin() + nc, better);
          std::sort(cand.begin(), cand.begin() + keep, better);
          for (int e = 0; e < keep; ++e) {
            const int c = cand[e].pos, b = c / n, i = c % n;
            const std::size_t from = static_cast<std::size_t>(q) * nb + b, to = static_cast<std::size_t>(q) * keep + e;
            const double* src = wbuf.data() + from * wcols + static_cast<std::size_t>(i) * r1;
            std::copy(src, src + r1, vnext.data() + to * r1);
            std::copy(path.data() + from * f, path.data() + from * f + j, path_next.data() + to * f);
            path_next[to * f + j] = i;
          }
        }
        std::swap(vcur, vnext);
        std::swap(path, path_next);
      }
      // The last step ranked by exact value, so each beam is sorted best first.
      for (int q = 0; q < np; ++q) {
        const Index p = p0 + q;
        for (int e = 0; e < kk; ++e) {
          const std::size_t at = static_cast<std::size_t>(q) * kk + e;
          for (int j = 0; j < f; ++j) res.candidates(p * kk + e, j) = path[at * f + j];
          res.values(p, e) = vcur[at];
        }
        res.best.row(p) = res.candidates.row(p * kk);
        res.best_value(p) = res.values(p, 0);
      }
    }
  }
  return res;
}

TopKResult top_k(const TensorTrain& t, const TopKConfig& config) {
  check_top_k_config(config, "top_k");
  TensorTrain o = t;
  o.orthogonalize_right();
  TopKConfig c = config;
  c.check_orthonormal = false;  // just made so
  return top_k_beam(o, no_prefix(1), c);
}

EntryRange estimate_range(const TensorTrain& t, int beam_width) {
  TopKConfig cfg;
  cfg.k = beam_width;
  check_top_k_config(cfg, "estimate_range");
  const int d = t.dims();
  // Norm ranking is blind to sign, so the beams on T and -T keep the same prefixes: they find the
  // entries of large magnitude. Subtracting the largest-magnitude entry b1 makes T - b1 (nearly)
  // one-signed, and there the largest magnitude is the opposite extreme.
  TensorTrain o = t;
  o.orthogonalize_right();
  cfg.check_orthonormal = false;  // just made so; -o too, since scaling by -1 only flips signs
  const TopKResult hi = top_k_beam(o, no_prefix(1), cfg);
  const TopKResult lo = top_k_beam((-1.0) * o, no_prefix(1), cfg);
  double b1 = 0.0;
  for (int j = 0; j < hi.k; ++j)
    if (std::abs(hi.values(0, j)) > std::abs(b1)) b1 = hi.values(0, j);
  for (int j = 0; j < lo.k; ++j)
    if (std::abs(lo.values(0, j)) > std::abs(b1)) b1 = -lo.values(0, j);
  TensorTrain shifted = t - TensorTrain::constant(t.sizes(), b1);
  if (b1 > 0) shifted *= -1.0;
  const TopKResult other = top_k(shifted, cfg);

  IndexBatch all(hi.k + lo.k + other.k, d);
  all << hi.candidates, lo.candidates, other.candidates;
  const Eigen::VectorXd v = t.eval(all);
  Index imin = 0, imax = 0;
  EntryRange r;
  r.min = v.minCoeff(&imin);
  r.max = v.maxCoeff(&imax);
  r.argmin.assign(all.row(imin).data(), all.row(imin).data() + d);
  r.argmax.assign(all.row(imax).data(), all.row(imax).data() + d);
  return r;
}

double positive_shift(const TensorTrain& t, double margin, int beam_width) {
  if (!(margin >= 0.0 && margin <= 1e6)) throw std::invalid_argument("positive_shift: margin = " + num(margin) + " is outside [0, 1e6]");
  const EntryRange r = estimate_range(t, beam_width);
  const double span = r.max - r.min;
  const double scale = span > 0 ? span : std::max(std::abs(r.max), 1.0);
  return -r.min + margin * scale;
}

TensorTrain prepare_for_top_k(const TensorTrain& t, double shift) {
  if (!std::isfinite(shift)) throw std::invalid_argument("prepare_for_top_k: shift = " + num(shift) + " is not finite");
  TensorTrain out = (shift == 0.0) ? t : t + TensorTrain::constant(t.sizes(), shift);
  out.orthogonalize_right();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Prioritised sampling
// ---------------------------------------------------------------------------------------------

namespace {

// The first failure a thread met, so the error reported is the same whatever the thread count.
struct SampleError {
  Index sample = -1;
  int dim = 0;
  int index = -1;  // -1: the whole marginal was not positive
  double value = 0.0;
  double largest = 0.0;
};

}  // namespace

IndexBatch sample_prioritized(const TensorTrain& t, const PrefixContraction& prefix, int per_point, const SampleConfig& config, std::mt19937_64& rng) {
  if (!(config.alpha >= 0.0 && config.alpha < 1.0)) throw std::invalid_argument("sample_prioritized: SampleConfig::alpha = " + num(config.alpha) + " is outside [0, 1)");
  if (!(config.negative_tol >= 0.0 && config.negative_tol < 1.0))
    throw std::invalid_argument("sample_prioritized: SampleConfig::negative_tol = " + num(config.negative_tol) + " is outside [0, 1)");
  if (per_point < 0) throw std::invalid_argument("sample_prioritized: per_point = " + std::to_string(per_point) + " is negative");
  const int d = t.dims(), m = prefix.dims;
  if (m < 0 || m >= d) throw std::invalid_argument("sample_prioritized: prefix fixes " + std::to_string(m) + " dimensions, need [0, " + std::to_string(d) + ")");
  if (prefix.left.cols() != t.rank(m))
    throw std::invalid_argument("sample_prioritized: prefix vectors have " + std::to_string(prefix.left.cols()) + " columns, the TT's rank r_" + std::to_string(m) + " is " +
                                std::to_string(t.rank(m)));
  const int f = d - m;
  const Index total = prefix.left.rows() * per_point;

  // q[j].col(i) = G_{m+j}[i] s_{m+j+1} where s_k = sum over dimensions k..d-1 of the tail: the
  // conditional marginal of index i at step j is then (current left vector) * q[j].col(i).
  std::vector<MatrixXd> q(f);
  Eigen::VectorXd s = Eigen::VectorXd::Ones(1);
  int nmax = 1;
  for (int j = f - 1; j >= 0; --j) {
    const int k = m + j, n = t.size(k);
    nmax = std::max(nmax, n);
    q[j].resize(t.rank(k), n);
    for (int i = 0; i < n; ++i) q[j].col(i).noalias() = t.slice(k, i) * s;
    s = q[j].rowwise().sum();
  }
  std::vector<std::uint64_t> seeds(total);
  for (auto& x : seeds) x = rng();

  const double beta = 1.0 / (1.0 - config.alpha);
  const int rmax = t.max_rank();
  IndexBatch out(total, f);
  SampleError first;
#pragma omp parallel if (total > kSampleChunk)
  {
    Eigen::RowVectorXd a(rmax), b(rmax), prob(nmax);
    SampleError mine;
#pragma omp for schedule(static, kSampleChunk)
    for (Index smp = 0; smp < total; ++smp) {
      std::uint64_t state = seeds[smp];
      const Index p = smp / per_point;
      a.head(t.rank(m)) = prefix.left.row(p);
      for (int j = 0; j < f; ++j) {
        const int k = m + j, r0 = t.rank(k), r1 = t.rank(k + 1), n = t.size(k);
        prob.head(n).noalias() = a.head(r0) * q[j];
        const double largest = prob.head(n).maxCoeff();
        if (!(largest > 0.0) || !std::isfinite(largest)) {
          if (mine.sample < 0) mine = {smp, k, -1, largest, largest};
          break;
        }
        bool bad = false;
        for (int i = 0; i < n && !bad; ++i) {
          const double x = prob(i);
          if (!std::isfinite(x) || x < -config.negative_tol * largest) {
            if (mine.sample < 0) mine = {smp, k, i, x, largest};
            bad = true;
          } else if (x < 0.0) {
            prob(i) = 0.0;  // round-off around a zero entry
          }
        }
        if (bad) break;
        if (config.alpha > 0.0)
          for (int i = 0; i < n; ++i) prob(i) = std::pow(prob(i) / largest, beta);  // dividing first keeps the power in [0, 1]
        double sum = 0.0;
        for (int i = 0; i < n; ++i) sum += prob(i);
        const double target = uniform01(state) * sum;
        int pick = -1, last_positive = 0;
        double cum = 0.0;
        for (int i = 0; i < n; ++i) {
          if (prob(i) > 0.0) last_positive = i;
          cum += prob(i);
          if (cum > target) {
            pick = i;
            break;
          }
        }
        if (pick < 0) pick = last_positive;  // target rounded up to the full sum
        out(smp, j) = pick;
        b.head(r1).noalias() = a.head(r0) * t.slice(k, pick);
        a.head(r1) = b.head(r1);
      }
    }
#pragma omp critical(lsp_tt_sample_error)
    if (mine.sample >= 0 && (first.sample < 0 || mine.sample < first.sample)) first = mine;
  }
  if (first.sample >= 0) {
    const Index p = first.sample / per_point;
    if (first.index < 0)
      throw std::invalid_argument("sample_prioritized: point " + std::to_string(p) + ": the conditional marginal of dimension " + std::to_string(first.dim) +
                                  " has largest value " + num(first.largest) + "; sampling needs a nonnegative TT with positive mass (shift it first)");
    throw std::invalid_argument("sample_prioritized: point " + std::to_string(p) + ": the conditional marginal of dimension " + std::to_string(first.dim) +
                                " is negative at index " + std::to_string(first.index) + " (" + num(first.value) + ", largest " + num(first.largest) +
                                "); sampling needs a nonnegative TT (shift it first)");
  }
  return out;
}

IndexBatch sample_prioritized(const TensorTrain& t, int n, const SampleConfig& config, std::mt19937_64& rng) {
  if (n < 0) throw std::invalid_argument("sample_prioritized: n = " + std::to_string(n) + " is negative");
  return sample_prioritized(t, no_prefix(1), n, config, rng);
}

}  // namespace lsp::tt
