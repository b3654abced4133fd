#include "trainer/ttpi/ttpi.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <mutex>
#include <string>
#include <unordered_map>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "common/tt/optimize.hpp"
#include "trainer/ttpi/metrics.hpp"

namespace lsp::trainer {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// splitmix64: decorrelated seeds for the many cross calls from one user seed.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t derive_seed(std::uint64_t seed, int iteration, int stream) {
  return mix(mix(seed) ^ (static_cast<std::uint64_t>(iteration) << 8) ^ static_cast<std::uint64_t>(stream));
}

void check_cross(const tt::CrossOptions& o, const std::string& name) {
  const std::string at = "TtpiConfig." + name + ".";
  check_range(at + "eps", o.eps, 0.0, std::numeric_limits<double>::infinity(), true, true);
  check_range(at + "rmax", o.rmax, 1, std::numeric_limits<int>::max());
  check_range(at + "max_sweeps", o.max_sweeps, 1, std::numeric_limits<int>::max());
}

// a / b, b a range (>= 0): 0 when both vanish, infinity when only b does.
double fraction(double a, double b) {
  if (b > 0.0) return a / b;
  return a > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

int max_rank(const std::vector<int>& r) { return r.empty() ? 0 : *std::max_element(r.begin(), r.end()); }

tt::IndexBatch state_columns(const tt::IndexBatch& idx, int ds) { return idx.leftCols(ds); }

// The fixed policy's first step from grid nodes, r(s, pi(s)) and f(s, pi(s)), memoised by flat node
// index. Why: one policy evaluation runs hundreds of one-step backups, each a cross over mostly the
// same (warm-started) nodes, and the policy query (top-k beam plus lookahead) costs far more than the
// V interpolation at the cached next state. Thread-safe: the cross calls its black box concurrently.
class StepCache {
 public:
  using Compute = std::function<void(const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> r, tt::PointBatch& xn)>;
  StepCache(const std::vector<int>& sizes, Compute compute) : compute_(std::move(compute)) {
    stride_.assign(sizes.size(), 1);
    for (int k = static_cast<int>(sizes.size()) - 2; k >= 0; --k) stride_[k] = stride_[k + 1] * static_cast<std::uint64_t>(sizes[k + 1]);
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    row_.clear();
    reward_.clear();
    next_.clear();
  }
  /// r and xn (resized to idx's shape: the state dimensions) at the nodes idx.
  void get(const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> r, tt::PointBatch& xn) {
    const Eigen::Index n = idx.rows(), d = idx.cols();
    std::vector<std::uint64_t> key(n);
    std::vector<std::int64_t> at(n, -1);
    std::vector<Eigen::Index> miss;
    for (Eigen::Index p = 0; p < n; ++p) {
      std::uint64_t f = 0;
      for (Eigen::Index k = 0; k < d; ++k) f += stride_[k] * static_cast<std::uint64_t>(idx(p, k));
      key[p] = f;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (Eigen::Index p = 0; p < n; ++p) {
        const auto it = row_.find(key[p]);
        if (it == row_.end())
          miss.push_back(p);
        else
          at[p] = it->second;
      }
    }
    tt::IndexBatch mi(static_cast<Eigen::Index>(miss.size()), d);
    for (std::size_t j = 0; j < miss.size(); ++j) mi.row(static_cast<Eigen::Index>(j)) = idx.row(miss[j]);
    Eigen::VectorXd mr(mi.rows());
    tt::PointBatch mx;
    if (mi.rows() > 0) compute_(mi, mr, mx);
    xn.resize(n, d);
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t j = 0; j < miss.size(); ++j) {
      const auto ins = row_.emplace(key[miss[j]], static_cast<std::int64_t>(reward_.size()));
      if (ins.second) {
        reward_.push_back(mr(static_cast<Eigen::Index>(j)));
        next_.emplace_back(mx.row(static_cast<Eigen::Index>(j)));
      }
    }
    for (Eigen::Index p = 0; p < n; ++p) {
      const std::int64_t q = at[p] >= 0 ? at[p] : row_.at(key[p]);
      r(p) = reward_[static_cast<std::size_t>(q)];
      xn.row(p) = next_[static_cast<std::size_t>(q)];
    }
  }

 private:
  Compute compute_;
  std::vector<std::uint64_t> stride_;
  std::mutex mutex_;
  std::unordered_map<std::uint64_t, std::int64_t> row_;
  std::vector<double> reward_;
  std::vector<Eigen::RowVectorXd> next_;
};

}  // namespace

const std::vector<ConfigField<TtpiConfig>>& ttpi_fields() {
  using F = ConfigField<TtpiConfig>;
  using C = TtpiConfig;
  static const std::vector<F> f = {
      F::integer("iterations", &C::iterations, 1, 100000),
      F::integer("value_backups", &C::value_backups, 1, 1000),
      F::integer("evaluation_steps", &C::evaluation_steps, 1, 10000),
      F::number("evaluation_tolerance", &C::evaluation_tolerance, 0.0, 1.0, false, true),
      F::integer("residual_points", &C::residual_points, 1, 1e6),
      F::integer("final_evaluation_backups", &C::final_evaluation_backups, 0, 100000),
      F::integer("final_evaluation_steps", &C::final_evaluation_steps, 0, 10000),
      F::number("value_round", &C::value_round, 0.0, 1.0, false, true),
      F::integer("value_rank", &C::value_rank, 0, 100000),
      F::number("advantage_round", &C::advantage_round, 0.0, 1.0, false, true),
      F::boolean("warm_start", &C::warm_start),
      F::integer("validation_starts", &C::validation_starts, 0, 1e6),
      F::number("validation_fraction", &C::validation_fraction, 0.0, 1.0, true),
      F::boolean("keep_best", &C::keep_best),
      F::integer("stop_patience", &C::stop_patience, 0, 100000)};
  return f;
}

void validate(const TtpiConfig& c) {
  check_fields(ttpi_fields(), c, "TtpiConfig");
  check_cross(c.value_cross, "value_cross");
  check_cross(c.advantage_cross, "advantage_cross");
  check_range("TtpiConfig.policy.top_k", c.policy.top_k, 1, 1e6);
  check_range("TtpiConfig.policy.shift_margin", c.policy.shift_margin, 0.0, 1e6);
  check_range("TtpiConfig.validation_rollout.steps", c.validation_rollout.steps, 1, std::numeric_limits<int>::max());
  check_range("TtpiConfig.validation_rollout.block", c.validation_rollout.block, 1, std::numeric_limits<int>::max());
}

TtpiResult train_ttpi(const skills::Skill& skill, const TtpiConfig& c, const IterationCallback& callback) {
  validate(c);
  const auto t_start = Clock::now();
  const tt::Grid& sg = skill.state_grid();
  const tt::Grid& ag = skill.action_grid();
  const tt::Grid full = sg.concat(ag);
  const int ds = sg.dims(), da = ag.dims();
  const double gamma = skill.gamma();

  std::mt19937_64 rng(derive_seed(c.seed, 0, 99));
  const tt::PointBatch validation = sample_states(sg, c.validation_starts, c.validation_fraction, rng);
  // The policy is refined with the V its advantage was built from (res.value when this is called).
  TtpiResult res;
  auto lookahead = [&](const tt::TensorTrain& v) { return policy::Lookahead{&skill, &v}; };
  auto validate_policy = [&]() {
    if (c.validation_starts == 0) return std::numeric_limits<double>::quiet_NaN();
    return policy::rollout(skill, res.policy.function(lookahead(res.value)), validation, c.validation_rollout).success_rate();
  };

  // The black boxes below are called concurrently on disjoint sub-batches (parallel_black_box): they
  // only read shared state (skill, grids, the previous V and policy) and allocate per call.
  auto split = [&](const tt::IndexBatch& idx, tt::PointBatch& x, tt::PointBatch& u) {
    const tt::PointBatch xu = full.values(idx);
    x = xu.leftCols(ds);
    u = xu.rightCols(da);
  };

  IterationStats it0;
  const auto t0 = Clock::now();
  // Held-out grid states of the residuals, the same in every iteration so that they compare.
  tt::IndexBatch held(c.residual_points, ds);
  for (int j = 0; j < ds; ++j) {
    std::uniform_int_distribution<int> node(0, sg.axis(j).size() - 1);
    for (int p = 0; p < c.residual_points; ++p) held(p, j) = node(rng);
  }
  // out = sum_{t<steps} gamma^t r(x_t, pi(x_t)) + gamma^steps v(x_steps) from the grid states idx, pi
  // the policy being evaluated (refined with *step_look when configured). The first action is taken at
  // the node (no interpolation, memoised), the later ones at the off-grid states the dynamics reach.
  const policy::Lookahead* step_look = nullptr;  // the lookahead of the policy being evaluated
  StepCache first_step(sg.sizes(), [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> r, tt::PointBatch& xn) {
    tt::PointBatch u;
    c.policy.refine ? res.policy.act(idx, *step_look, u) : res.policy.act(idx, u);
    const tt::PointBatch x = sg.values(idx);
    skill.reward(x, u, r);
    skill.step(x, u, xn);
  });
  auto backup = [&](const tt::IndexBatch& idx, const tt::TensorTrain& v, int steps, Eigen::Ref<Eigen::VectorXd> out) {
    tt::PointBatch x, u, xn;
    Eigen::VectorXd r(idx.rows());
    first_step.get(idx, r, x);
    out = r;
    double discount = gamma;
    for (int t = 1; t < steps; ++t) {
      c.policy.refine ? res.policy.act(x, *step_look, u) : res.policy.act(x, u);
      skill.reward(x, u, r);
      skill.step(x, u, xn);
      out += discount * r;
      discount *= gamma;
      x.swap(xn);
    }
    out += discount * v.eval(sg, x);
  };

  // Iteration 0: A = reward TT normalised by its largest magnitude, V = 0 (reference TTPI start).
  {
    tt::CrossOptions o = c.advantage_cross;
    o.seed = derive_seed(c.seed, 0, 1);
    o.parallel_black_box = true;
    auto reward_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
      tt::PointBatch x, u;
      split(idx, x, u);
      skill.reward(x, u, out);
    };
    tt::CrossResult rc = tt::cross(full.sizes(), reward_box, o);
    const tt::EntryRange range = tt::estimate_range(rc.tt);
    const double m = std::max(std::abs(range.min), std::abs(range.max));
    res.reward_scale = (m > 0.0 && std::isfinite(m)) ? m : 1.0;
    res.advantage = (1.0 / res.reward_scale) * rc.tt;
    it0.advantage = rc.stats;
  }
  res.value = tt::TensorTrain::constant(sg.sizes(), 0.0);
  res.policy_value = res.value;
  res.policy = policy::TtPolicy::from_advantage(res.advantage, sg, ag, c.policy);
  it0.value_error_bound = it0.bellman_residual = std::numeric_limits<double>::quiet_NaN();
  it0.validation_success = validate_policy();
  it0.seconds = since(t0);
  res.history.push_back(it0);
  spdlog::info("{} ttpi it 0/{}: reward cross rank {} ({} evals, {:.2f} s), scale {:.4g}; validation success {:.3f} ({:.1f} s)",
               skill.name(), c.iterations, max_rank(it0.advantage.ranks), it0.advantage.evaluations, it0.advantage.seconds,
               res.reward_scale, it0.validation_success, it0.seconds);
  const double inv_scale = 1.0 / res.reward_scale;
  bool keep_going = !callback || callback(it0, res);

  // Best model so far by validation success (keep_best): V, A, policy and its iteration.
  struct Snapshot {
    tt::TensorTrain value, advantage;
    policy::TtPolicy policy;
    int iteration = -1;
  } best;
  const bool select = c.keep_best && c.validation_starts > 0;
  // Best validation success so far (ties count as new bests: the later model is kept) and the
  // iterations since it, for keep_best and stop_patience.
  double best_success = -1.0;
  int since_best = 0;

  tt::CrossPivots value_pivots, advantage_pivots;
  bool have_value_pivots = false, have_advantage_pivots = false;
  // Policy evaluation of the policy refined with v_look (fixed during the backups), from v: k-step
  // backups until the contraction bound is met, the held-out change stagnates at the cross's noise
  // floor, or max_backups; fills st's value fields. `label` decorrelates the cross seeds.
  auto evaluate = [&](const tt::TensorTrain& v_look, tt::TensorTrain v, int max_backups, int k, int label, IterationStats& st) {
    const double gk = std::pow(gamma, k);
    const policy::Lookahead look = lookahead(v_look);
    step_look = &look;
    first_step.clear();
    Eigen::VectorXd v_held = v.eval(held);
    std::vector<double> deltas;
    long value_evals = 0;
    for (int b = 0; b < max_backups; ++b) {
      const tt::TensorTrain& v_old = v;
      auto bellman_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) { backup(idx, v_old, k, out); };
      tt::CrossOptions o = c.value_cross;
      o.seed = derive_seed(c.seed, label, 10 + b);
      o.parallel_black_box = true;
      tt::CrossResult cr = tt::cross(sg.sizes(), bellman_box, o, (c.warm_start && have_value_pivots) ? &value_pivots : nullptr);
      if (c.value_round > 0.0 || c.value_rank > 0) cr.tt.round(c.value_round, c.value_rank > 0 ? c.value_rank : std::numeric_limits<int>::max());
      value_evals += cr.stats.evaluations;
      st.value = cr.stats;
      value_pivots = std::move(cr.pivots);
      have_value_pivots = true;
      v = std::move(cr.tt);
      // |V_new - V^pi| <= gamma^k / (1 - gamma^k) |T^k V_old - V_old| (T^k a gamma^k-contraction in the
      // max norm), V_new ~= T^k V_old up to the cross error; measured on the held-out states.
      const Eigen::VectorXd v_new = v.eval(held);
      const double range = v_new.maxCoeff() - v_new.minCoeff();
      const double delta = (v_new - v_held).cwiseAbs().maxCoeff();
      deltas.push_back(delta);
      st.value_error_bound = fraction(gk / (1.0 - gk) * delta, range);
      st.backups = b + 1;
      v_held = v_new;
      spdlog::debug("{} ttpi it {} backup {}: V rank {} ({} evals, err {:.2g}), error bound {:.3g} of the range {:.4g}", skill.name(), label,
                    b + 1, v.max_rank(), cr.stats.evaluations, cr.stats.error_estimate, st.value_error_bound, range);
      if (c.evaluation_tolerance > 0.0 && st.value_error_bound <= c.evaluation_tolerance) break;
      // Without cross errors the change shrinks by gamma^k per backup; when it has not shrunk over
      // `window` backups (expected: a factor gamma^(k window) <= 0.82) it is the cross's noise,
      // which further backups do not remove.
      const int window = std::max(1, static_cast<int>(std::ceil(20.0 / k)));
      if (c.evaluation_tolerance > 0.0 && b >= window && delta >= deltas[b - window]) {
        spdlog::debug("{} ttpi it {}: evaluation stagnates at the cross noise floor after {} backups", skill.name(), label, b + 1);
        break;
      }
    }
    st.value.evaluations = value_evals;
    st.value.ranks = v.ranks();
    Eigen::VectorXd one_step(held.rows());
    backup(held, v, 1, one_step);
    st.bellman_residual = fraction((v_held - one_step).cwiseAbs().maxCoeff(), v_held.maxCoeff() - v_held.minCoeff());
    return v;
  };

  for (int iter = 1; iter <= c.iterations && keep_going; ++iter) {
    const auto t_iter = Clock::now();
    IterationStats st;
    st.iteration = iter;

    // (1) Policy evaluation of pi_{k-1} (refined with the V it was built from), warm-started from it.
    res.value = evaluate(res.value, res.value, c.value_backups, c.evaluation_steps, iter, st);

    // (2) Advantage A(s, a) = (r(s, a) + gamma (V(f(s, a)) - V(s))) / reward_scale on the state x action grid.
    {
      auto advantage_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
        tt::PointBatch x, u, xn;
        split(idx, x, u);
        Eigen::VectorXd r(idx.rows());
        skill.reward(x, u, r);
        skill.step(x, u, xn);
        out = inv_scale * (r + gamma * (res.value.eval(sg, xn) - res.value.eval(state_columns(idx, ds))));
      };
      tt::CrossOptions o = c.advantage_cross;
      o.seed = derive_seed(c.seed, iter, 2);
      o.parallel_black_box = true;
      tt::CrossResult cr = tt::cross(full.sizes(), advantage_box, o, (c.warm_start && have_advantage_pivots) ? &advantage_pivots : nullptr);
      if (c.advantage_round > 0.0) cr.tt.round(c.advantage_round);
      st.advantage = cr.stats;
      st.advantage.ranks = cr.tt.ranks();
      advantage_pivots = std::move(cr.pivots);
      have_advantage_pivots = true;
      res.advantage = std::move(cr.tt);
    }

    // (3) Policy model: A shifted positive, right-orthogonalised.
    res.policy = policy::TtPolicy::from_advantage(res.advantage, sg, ag, c.policy);
    res.policy_value = res.value;
    res.iterations = iter;
    res.model_iteration = iter;
    st.validation_success = validate_policy();
    if (st.validation_success >= best_success) {
      best_success = st.validation_success, since_best = 0;
      if (select) best = {res.value, res.advantage, res.policy, iter};
    } else {
      ++since_best;
    }
    st.seconds = since(t_iter);
    res.history.push_back(st);
    // ETA at the last iteration's pace: ranks, and with them the cost, grow over the iterations, so
    // the mean pace so far would promise more than the last one.
    spdlog::info("{} ttpi it {}/{}: V rank {} ({} backups x {} steps, {} evals, err {:.2g}; error bound {:.2g}, Bellman residual {:.2g} of the "
                 "range) A rank {} ({} evals, {:.2f} s, err {:.2g}); {:.2f} s; validation success {:.3f}; ETA {:.0f} s",
                 skill.name(), iter, c.iterations, max_rank(st.value.ranks), st.backups, c.evaluation_steps, st.value.evaluations, st.value.error_estimate,
                 st.value_error_bound, st.bellman_residual, max_rank(st.advantage.ranks), st.advantage.evaluations, st.advantage.seconds,
                 st.advantage.error_estimate, st.seconds, st.validation_success, st.seconds * (c.iterations - iter));
    res.seconds = since(t_start);
    keep_going = !callback || callback(st, res);
    if (c.stop_patience > 0 && c.validation_starts > 0 && since_best >= c.stop_patience && keep_going) {
      spdlog::info("{} ttpi: validation success below the best ({:.3f}) for {} iterations: stopping", skill.name(), best_success, since_best);
      keep_going = false;
      res.patience_stop = true;
    }
  }
  res.stopped = res.iterations < c.iterations && !res.patience_stop;
  if (select && best.iteration >= 1 && best.iteration < res.iterations) {
    spdlog::info("{} ttpi: keeping the model of iteration {} (validation success {:.3f}; last iteration {:.3f})", skill.name(),
                 best.iteration, best_success, res.history.back().validation_success);
    res.value = std::move(best.value);
    res.advantage = std::move(best.advantage);
    res.policy = std::move(best.policy);
    res.model_iteration = best.iteration;
  }
  res.policy_value = res.value;
  if (c.final_evaluation_backups > 0) {
    const auto t_final = Clock::now();
    res.final_evaluation.iteration = res.iterations + 1;
    const int k_final = c.final_evaluation_steps > 0 ? c.final_evaluation_steps : c.evaluation_steps;
    res.value = evaluate(res.policy_value, res.value, c.final_evaluation_backups, k_final, res.iterations + 1, res.final_evaluation);
    res.final_evaluation.seconds = since(t_final);
    const IterationStats& f = res.final_evaluation;
    spdlog::info("{} ttpi final evaluation of the kept policy: V rank {} ({} backups x {} steps, {} evals; error bound {:.2g}, Bellman "
                 "residual {:.2g} of the range); {:.2f} s",
                 skill.name(), res.value.max_rank(), f.backups, k_final, f.value.evaluations, f.value_error_bound, f.bellman_residual, f.seconds);
  }
  res.seconds = since(t_start);
  long evals = 0;
  for (const auto& h : res.history) evals += h.value.evaluations + h.advantage.evaluations;
  evals += res.final_evaluation.value.evaluations;
  spdlog::info("{} ttpi done: {} iterations{} in {:.1f} s, {} evaluations, model of iteration {}: V rank {}, A rank {}, validation success {:.3f}",
               skill.name(), res.iterations, res.stopped ? " (stopped early)" : "", res.seconds, evals, res.model_iteration,
               res.value.max_rank(), res.advantage.max_rank(), res.history[res.model_iteration].validation_success);
  return res;
}

}  // namespace lsp::trainer
