#pragma once
// TtPolicy: the TTPI policy. A model P(s, a) over the state x action grid (the advantage shifted
// positive and right-orthogonalised) is conditioned on the state and searched by a deterministic
// top-k beam over the action dimensions; categorical actions are exact nodes.

#include <functional>

#include <Eigen/Core>

#include "common/skills/skill.hpp"
#include "common/tt/grid.hpp"
#include "common/tt/optimize.hpp"
#include "common/tt/tensor_train.hpp"

namespace lsp::policy {

/// A batched policy: u.row(p) = pi(x.row(p)). u is resized to (x.rows(), action dims). Implementations
/// used from OpenMP threads (rollout()) must be thread-safe.
using PolicyFunction = std::function<void(const tt::PointBatch& x, tt::PointBatch& u)>;

struct TtPolicyConfig {
  /// Beam width of the top-k search over the action dimensions (candidates kept per state); [1, 1e6].
  int top_k = 10;
  /// Shift margin when building from a raw advantage, as a fraction of its (estimated) range; [0, 1e6].
  double shift_margin = 0.1;
  /// Local refinement (see Lookahead): re-rank the top-k candidates by a one-step lookahead.
  bool refine = true;
};

/// What the local refinement needs: the simulator and the value function. Among the top-k candidates
/// of the TT search, the action maximising Q(s, a) = r(s, a) + gamma V(f(s, a)) (V in reward units,
/// as TTPI stores it) is chosen. Why: the TT policy interpolates A in the state, and between two nodes the
/// interpolated A can prefer "stop" although every node of the cell prefers moving towards the goal
/// from inside it (A at the goal node penalises any motion); the lookahead evaluates V exactly where
/// the step lands. The pointers are not owned and must outlive the policy function.
struct Lookahead {
  const skills::Skill* skill = nullptr;
  const tt::TensorTrain* value = nullptr;
  /// Optional: a constraint the skill's model does not know (in a simulator, the object staying on
  /// its support), true when the step from `state` to the predicted `next` is allowed. The best
  /// allowed candidate is chosen; when none is allowed, the best of all (the constraint then
  /// constrains nothing rather than stopping the skill).
  std::function<bool(const Eigen::Ref<const Eigen::RowVectorXd>& state, const Eigen::Ref<const Eigen::RowVectorXd>& next)> admissible;
};

class TtPolicy {
 public:
  TtPolicy() = default;
  /// model: a TT over state_grid.concat(action_grid) (state modes first) whose cores after the state
  /// cores are right-orthonormal (as prepare_for_top_k makes them). Throws std::invalid_argument when
  /// the sizes do not match the grids, a grid is empty, top_k is out of range or the action cores are
  /// not right-orthonormal (tolerance 1e-6, far above round-off of an orthogonalisation).
  TtPolicy(tt::TensorTrain model, tt::Grid state_grid, tt::Grid action_grid, TtPolicyConfig config = {});

  /// Builds the model from a raw advantage A: A + positive_shift(A, margin), right-orthogonalised.
  static TtPolicy from_advantage(const tt::TensorTrain& advantage, tt::Grid state_grid, tt::Grid action_grid,
                                 TtPolicyConfig config = {});

  /// Actions at continuous states (interpolated state cores, clamped to the box), N x action dims.
  /// Thread-safe (const); OpenMP-parallel inside when called outside a parallel region.
  void act(const tt::PointBatch& x, tt::PointBatch& u) const;
  /// Actions at grid-node states (N x state dims indices): no interpolation. Thread-safe.
  void act(const tt::IndexBatch& state_idx, tt::PointBatch& u) const;
  /// Action node indices at continuous states, N x action dims.
  tt::IndexBatch act_indices(const tt::PointBatch& x) const;

  /// Actions refined by one-step lookahead among the top-k candidates (continuous or grid-node states).
  /// When top_k covers every action the candidates are all actions in index order (no beam over A:
  /// the lookahead alone decides, ties to the lower index). Throws std::invalid_argument when the lookahead's skill or value does not match the grids.
  void act(const tt::PointBatch& x, const Lookahead& look, tt::PointBatch& u) const;
  void act(const tt::IndexBatch& state_idx, const Lookahead& look, tt::PointBatch& u) const;

  /// This policy as a PolicyFunction (captures this object by reference: keep it alive). With a
  /// lookahead and config().refine, the refined policy; otherwise the plain TT argmax.
  PolicyFunction function(const Lookahead& look = {}) const;

  const tt::TensorTrain& model() const { return model_; }
  const tt::Grid& state_grid() const { return state_grid_; }
  const tt::Grid& action_grid() const { return action_grid_; }
  const TtPolicyConfig& config() const { return config_; }

 private:
  /// The top-k actions of A per state, (N k) x action dims, best first.
  tt::IndexBatch top_candidates(const tt::PrefixContraction& prefix) const;
  /// Lookahead among `top` (rows [p k, (p + 1) k) for state p), or among every action when `top` is empty.
  void refine(const tt::PointBatch& x, const tt::IndexBatch& top, const Lookahead& look, tt::PointBatch& u) const;
  void check_lookahead(const Lookahead& look) const;

  tt::TensorTrain model_;
  tt::Grid state_grid_;
  tt::Grid action_grid_;
  TtPolicyConfig config_;
  /// All action multi-indices in index order when top_k covers them (else empty).
  tt::IndexBatch every_action_;
};

}  // namespace lsp::policy
