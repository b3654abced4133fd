#include "common/policy/tt_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>


namespace lsp::policy {
namespace {

void check_config(const TtPolicyConfig& c) {
  if (c.top_k < 1 || c.top_k > 1000000)
    throw std::invalid_argument("TtPolicyConfig.top_k = " + std::to_string(c.top_k) + " is out of range; allowed [1, 1000000]");
  if (!(c.shift_margin >= 0.0 && c.shift_margin <= 1e6))
    throw std::invalid_argument("TtPolicyConfig.shift_margin = " + std::to_string(c.shift_margin) + " is out of range; allowed [0, 1e6]");
}

void check_shapes(const tt::TensorTrain& model, const tt::Grid& sg, const tt::Grid& ag) {
  if (sg.dims() < 1 || ag.dims() < 1) throw std::invalid_argument("TtPolicy: state and action grids need at least one axis each");
  if (model.dims() != sg.dims() + ag.dims())
    throw std::invalid_argument("TtPolicy: model has " + std::to_string(model.dims()) + " dimensions, state + action grids have " +
                                std::to_string(sg.dims() + ag.dims()));
  const std::vector<int> sizes = sg.concat(ag).sizes();
  for (int k = 0; k < model.dims(); ++k)
    if (model.size(k) != sizes[k])
      throw std::invalid_argument("TtPolicy: model dimension " + std::to_string(k) + " has " + std::to_string(model.size(k)) +
                                  " nodes, the grid axis has " + std::to_string(sizes[k]));
}

}  // namespace

TtPolicy::TtPolicy(tt::TensorTrain model, tt::Grid state_grid, tt::Grid action_grid, TtPolicyConfig config)
    : model_(std::move(model)), state_grid_(std::move(state_grid)), action_grid_(std::move(action_grid)), config_(config) {
  check_config(config_);
  check_shapes(model_, state_grid_, action_grid_);
  // The beam ranks prefixes by norm, which equals the slice norm only with right-orthonormal remaining
  // cores; 1e-6 is far above the round-off of an orthogonalisation (~1e-14) and far below a real defect.
  const double err = tt::right_orthonormality_error(model_, state_grid_.dims() + 1);
  if (!(err <= 1e-6))
    throw std::invalid_argument("TtPolicy: action cores of the model are not right-orthonormal (error " + std::to_string(err) +
                                " > 1e-6); build it with prepare_for_top_k or TtPolicy::from_advantage");
  const std::vector<int> sizes = action_grid_.sizes();
  long long count = 1;
  for (int s : sizes) count *= s;
  if (config_.top_k >= count) {
    every_action_.resize(static_cast<Eigen::Index>(count), action_grid_.dims());
    for (Eigen::Index j = 0; j < every_action_.rows(); ++j) {
      Eigen::Index rest = j;  // the last axis varies fastest
      for (int a = action_grid_.dims() - 1; a >= 0; --a) {
        every_action_(j, a) = static_cast<int>(rest % sizes[a]);
        rest /= sizes[a];
      }
    }
  }
}

TtPolicy TtPolicy::from_advantage(const tt::TensorTrain& advantage, tt::Grid state_grid, tt::Grid action_grid, TtPolicyConfig config) {
  check_config(config);
  check_shapes(advantage, state_grid, action_grid);
  const double shift = tt::positive_shift(advantage, config.shift_margin);
  return TtPolicy(tt::prepare_for_top_k(advantage, shift), std::move(state_grid), std::move(action_grid), config);
}

tt::IndexBatch TtPolicy::act_indices(const tt::PointBatch& x) const {
  if (x.cols() != state_grid_.dims())
    throw std::invalid_argument("TtPolicy::act: state batch has " + std::to_string(x.cols()) + " columns, expected " +
                                std::to_string(state_grid_.dims()));
  const tt::PrefixContraction prefix = tt::condition_prefix(model_, state_grid_, x);
  tt::TopKConfig tk;
  tk.k = config_.top_k;
  tk.check_orthonormal = false;  // checked once in the constructor
  return tt::top_k_beam(model_, prefix, tk).best;
}

void TtPolicy::act(const tt::PointBatch& x, tt::PointBatch& u) const {
  if (x.rows() == 0) {
    u.resize(0, action_grid_.dims());
    return;
  }
  u = action_grid_.values(act_indices(x));
}

void TtPolicy::act(const tt::IndexBatch& state_idx, tt::PointBatch& u) const {
  if (state_idx.cols() != state_grid_.dims())
    throw std::invalid_argument("TtPolicy::act: state index batch has " + std::to_string(state_idx.cols()) + " columns, expected " +
                                std::to_string(state_grid_.dims()));
  if (state_idx.rows() == 0) {
    u.resize(0, action_grid_.dims());
    return;
  }
  const tt::PrefixContraction prefix = tt::condition_prefix(model_, state_idx);
  tt::TopKConfig tk;
  tk.k = config_.top_k;
  tk.check_orthonormal = false;
  u = action_grid_.values(tt::top_k_beam(model_, prefix, tk).best);
}

void TtPolicy::check_lookahead(const Lookahead& look) const {
  if (look.skill == nullptr || look.value == nullptr) throw std::invalid_argument("TtPolicy: lookahead without skill or value");
  if (!(look.skill->state_grid() == state_grid_) || !(look.skill->action_grid() == action_grid_))
    throw std::invalid_argument("TtPolicy: lookahead skill '" + look.skill->name() + "' has other grids than the policy");
  if (look.value->sizes() != state_grid_.sizes()) throw std::invalid_argument("TtPolicy: lookahead value does not match the state grid");
}

tt::IndexBatch TtPolicy::top_candidates(const tt::PrefixContraction& prefix) const {
  tt::TopKConfig tk;
  tk.k = config_.top_k;
  tk.check_orthonormal = false;
  return tt::top_k_beam(model_, prefix, tk).candidates;
}

void TtPolicy::refine(const tt::PointBatch& x, const tt::IndexBatch& top, const Lookahead& look, tt::PointBatch& u) const {
  const bool every = top.rows() == 0;
  const Eigen::Index n = x.rows(), k = every ? every_action_.rows() : top.rows() / n;
  const tt::PointBatch every_u = every ? action_grid_.values(every_action_) : tt::PointBatch();
  u.resize(n, action_grid_.dims());
  // Blocks of about 4096 (state, action) pairs, each one step, one reward and one V evaluation: the
  // buffers are reused and stay in cache, where N k rows at once were fresh pages every call (their
  // page faults took a fifth of push's training).
  const Eigen::Index block = std::max<Eigen::Index>(1, 4096 / k);
  tt::PointBatch xs, us, xn;
  Eigen::VectorXd r, q;
  for (Eigen::Index p0 = 0; p0 < n; p0 += block) {
    const Eigen::Index b = std::min(block, n - p0);
    xs.resize(b * k, x.cols());
    for (Eigen::Index p = 0; p < b; ++p) xs.middleRows(p * k, k) = x.row(p0 + p).replicate(k, 1);
    if (every)
      us = every_u.replicate(b, 1);
    else
      us = action_grid_.values(top.middleRows(p0 * k, b * k));
    r.resize(b * k);
    look.skill->reward(xs, us, r);
    look.skill->step(xs, us, xn);
    q = r + look.skill->gamma() * look.value->eval(state_grid_, xn);
    for (Eigen::Index p = 0; p < b; ++p) {
      Eigen::Index j = 0;
      // Ties keep the earlier candidate (higher A, or lower index), so the refinement is deterministic.
      for (Eigen::Index c = 1; c < k; ++c)
        if (q(p * k + c) > q(p * k + j)) j = c;
      if (look.admissible && !look.admissible(x.row(p0 + p), xn.row(p * k + j))) {
        Eigen::Index best = -1;
        for (Eigen::Index c = 0; c < k; ++c)
          if ((best < 0 || q(p * k + c) > q(p * k + best)) && look.admissible(x.row(p0 + p), xn.row(p * k + c))) best = c;
        if (best >= 0) j = best;
      }
      u.row(p0 + p) = us.row(p * k + j);
    }
  }
}

void TtPolicy::act(const tt::PointBatch& x, const Lookahead& look, tt::PointBatch& u) const {
  check_lookahead(look);
  if (x.cols() != state_grid_.dims())
    throw std::invalid_argument("TtPolicy::act: state batch has " + std::to_string(x.cols()) + " columns, expected " +
                                std::to_string(state_grid_.dims()));
  if (x.rows() == 0) {
    u.resize(0, action_grid_.dims());
    return;
  }
  // Every action as a candidate needs no conditioning of A on the states.
  refine(x, every_action_.rows() > 0 ? tt::IndexBatch() : top_candidates(tt::condition_prefix(model_, state_grid_, x)), look, u);
}

void TtPolicy::act(const tt::IndexBatch& state_idx, const Lookahead& look, tt::PointBatch& u) const {
  check_lookahead(look);
  if (state_idx.cols() != state_grid_.dims())
    throw std::invalid_argument("TtPolicy::act: state index batch has " + std::to_string(state_idx.cols()) + " columns, expected " +
                                std::to_string(state_grid_.dims()));
  if (state_idx.rows() == 0) {
    u.resize(0, action_grid_.dims());
    return;
  }
  refine(state_grid_.values(state_idx), every_action_.rows() > 0 ? tt::IndexBatch() : top_candidates(tt::condition_prefix(model_, state_idx)),
         look, u);
}

PolicyFunction TtPolicy::function(const Lookahead& look) const {
  if (config_.refine && look.skill != nullptr) {
    check_lookahead(look);
    return [this, look](const tt::PointBatch& x, tt::PointBatch& u) { act(x, look, u); };
  }
  return [this](const tt::PointBatch& x, tt::PointBatch& u) { act(x, u); };
}

}  // namespace lsp::policy
