#pragma once
// Policy evaluation: V^pi of a fixed TT policy over the skill's state grid (paper Eq. 14, reward
// units), by TT-cross k-step Bellman backups V <- sum_{t<k} gamma^t r(x_t, pi(x_t)) + gamma^k V(x_k),
// warm-started, until the contraction bound on |V - V^pi| meets a tolerance. TTPI runs one per policy
// iteration and one on the kept policy; `lsp-train evaluate` runs one on a stored model.

#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <unordered_map>
#include <vector>

#include "common/policy/tt_policy.hpp"
#include "common/skills/skill.hpp"
#include "common/tt/cross.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::trainer {

/// How one evaluation runs.
struct EvaluationSettings {
  /// Most backups (each one TT-cross of V); >= 1.
  int max_backups = 1;
  /// Policy steps k of one backup; >= 1.
  int steps = 1;
  /// Stop after the first backup whose bound gamma^k / (1 - gamma^k) max|V_new - V_old| (held-out
  /// states) is at most this fraction of V's range there; 0 = always max_backups.
  double tolerance = 0.0;
  /// The cross of V (its seed is derived per backup from `seed`).
  tt::CrossOptions cross{};
  /// Relative SVD rounding of V after each cross and the largest rank kept (0 = no bound).
  double value_round = 0.0;
  int value_rank = 0;
  /// Start each cross from the pivots of the previous one (kept across runs of one PolicyEvaluation).
  bool warm_start = true;
  std::uint64_t seed = 1;
};

/// What one evaluation did.
struct EvaluationStats {
  /// The last backup's cross; evaluations summed over all backups, ranks those of the result.
  tt::CrossStats cross;
  int backups = 0;
  /// Contraction bound on max|V - V^pi| after the last backup, fraction of V's range (held-out states).
  double error_bound = 0.0;
  /// One-step Bellman residual max|V - (r + gamma V o f o pi)| on the held-out states, fraction of V's range.
  double bellman_residual = 0.0;
  double seconds = 0.0;
};

/// n grid states (node indices, n x grid dims) drawn uniformly, axis by axis: the held-out states of
/// an evaluation.
tt::IndexBatch random_nodes(const tt::Grid& grid, int n, std::mt19937_64& rng);

/// V rounded as the settings say: relative SVD tolerance rel_tol (0 = none) and at most max_rank
/// (0 = no bound).
void round_value(tt::TensorTrain& v, double rel_tol, int max_rank);

/// The seed of stream `stream` of step `step` from one user seed (splitmix64: decorrelated seeds for
/// the many cross calls of a training).
std::uint64_t derive_seed(std::uint64_t seed, int step, int stream);

class PolicyEvaluation {
 public:
  /// held: grid states (N x state dims, N >= 1) of the error bound and the Bellman residual.
  PolicyEvaluation(const skills::Skill& skill, tt::IndexBatch held);

  /// V^pi of `policy` (refined with *look when look is not null) from the start v. `label`
  /// decorrelates the cross seeds of different runs. Throws std::invalid_argument on bad settings.
  tt::TensorTrain run(const policy::TtPolicy& policy, const policy::Lookahead* look, tt::TensorTrain v, const EvaluationSettings& s,
                      int label, EvaluationStats& stats);

 private:
  // R = sum_{t<k} gamma^t r_t and x_k of k policy steps from grid nodes (the first action at the
  // node, no interpolation; the later ones at the off-grid states the dynamics reach).
  void roll(const tt::IndexBatch& idx, int k, Eigen::Ref<Eigen::VectorXd> reward, tt::PointBatch& x_k) const;
  // roll() memoised by flat node index for the current run. Why: the hundreds of warm-started
  // crosses of one evaluation ask for mostly the same nodes, and k policy steps (a top-k beam and a
  // lookahead each) cost far more than the one interpolation of V at the cached x_k.
  void cached_roll(const tt::IndexBatch& idx, int k, Eigen::Ref<Eigen::VectorXd> reward, tt::PointBatch& x_k);

  const skills::Skill& skill_;
  tt::IndexBatch held_;
  std::vector<std::uint64_t> stride_;
  // The policy of the current run.
  const policy::TtPolicy* policy_ = nullptr;
  const policy::Lookahead* look_ = nullptr;
  // The cache: row of a node in reward_ / next_ (state dims doubles per row). Thread-safe: the cross
  // calls its black box concurrently on disjoint sub-batches.
  std::mutex mutex_;
  std::unordered_map<std::uint64_t, std::int64_t> row_;
  std::vector<double> reward_, next_;
  tt::CrossPivots pivots_;
  bool have_pivots_ = false;
};

}  // namespace lsp::trainer
