#include "trainer/ttpi/ttpi.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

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
  auto bad = [&](const std::string& f, const std::string& v, const std::string& range) {
    throw std::invalid_argument("TtpiConfig." + name + "." + f + " = " + v + " is out of range; allowed " + range);
  };
  if (!(o.eps > 0.0) || !std::isfinite(o.eps)) bad("eps", std::to_string(o.eps), "(0, inf)");
  if (o.rmax < 1) bad("rmax", std::to_string(o.rmax), ">= 1");
  if (o.max_sweeps < 1) bad("max_sweeps", std::to_string(o.max_sweeps), ">= 1");
}

int max_rank(const std::vector<int>& r) { return r.empty() ? 0 : *std::max_element(r.begin(), r.end()); }

tt::IndexBatch state_columns(const tt::IndexBatch& idx, int ds) { return idx.leftCols(ds); }

}  // namespace

void validate(const TtpiConfig& c) {
  auto bad = [](const std::string& f, const std::string& v, const std::string& range) {
    throw std::invalid_argument("TtpiConfig." + f + " = " + v + " is out of range; allowed " + range);
  };
  if (c.iterations < 1 || c.iterations > 100000) bad("iterations", std::to_string(c.iterations), "[1, 100000]");
  if (c.value_backups < 1 || c.value_backups > 1000) bad("value_backups", std::to_string(c.value_backups), "[1, 1000]");
  check_cross(c.value_cross, "value_cross");
  check_cross(c.advantage_cross, "advantage_cross");
  if (!(c.value_round >= 0.0 && c.value_round < 1.0)) bad("value_round", std::to_string(c.value_round), "[0, 1)");
  if (!(c.advantage_round >= 0.0 && c.advantage_round < 1.0)) bad("advantage_round", std::to_string(c.advantage_round), "[0, 1)");
  if (c.policy.top_k < 1 || c.policy.top_k > 1000000) bad("policy.top_k", std::to_string(c.policy.top_k), "[1, 1000000]");
  if (!(c.policy.shift_margin >= 0.0 && c.policy.shift_margin <= 1e6)) bad("policy.shift_margin", std::to_string(c.policy.shift_margin), "[0, 1e6]");
  if (c.validation_starts < 0 || c.validation_starts > 1000000) bad("validation_starts", std::to_string(c.validation_starts), "[0, 1000000]");
  if (!(c.validation_fraction > 0.0 && c.validation_fraction <= 1.0)) bad("validation_fraction", std::to_string(c.validation_fraction), "(0, 1]");
  if (c.stop_patience < 0 || c.stop_patience > 100000) bad("stop_patience", std::to_string(c.stop_patience), "[0, 100000]");
  if (c.validation_rollout.steps < 1) bad("validation_rollout.steps", std::to_string(c.validation_rollout.steps), ">= 1");
  if (c.validation_rollout.block < 1) bad("validation_rollout.block", std::to_string(c.validation_rollout.block), ">= 1");
}

TtpiResult train_ttpi(const skills::Skill& skill, const TtpiConfig& c, const IterationCallback& callback) {
  validate(c);
  const auto t_start = Clock::now();
  const tt::Grid& sg = skill.state_grid();
  const tt::Grid& ag = skill.action_grid();
  const tt::Grid full = sg.concat(ag);
  const int ds = sg.dims(), da = ag.dims();
  const double dt = skill.dt(), gamma = skill.gamma();

  std::mt19937_64 rng(derive_seed(c.seed, 0, 99));
  const tt::PointBatch validation = sample_states(sg, c.validation_starts, c.validation_fraction, rng);
  // The policy is refined with the V its advantage was built from (res.value when this is called).
  TtpiResult res;
  auto lookahead = [&](const tt::TensorTrain& v) { return policy::Lookahead{&skill, &v, res.value_scale}; };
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
  res.value_scale = res.reward_scale / dt;
  res.value = tt::TensorTrain::constant(sg.sizes(), 0.0);
  res.policy = policy::TtPolicy::from_advantage(res.advantage, sg, ag, c.policy);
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
  for (int iter = 1; iter <= c.iterations && keep_going; ++iter) {
    const auto t_iter = Clock::now();
    IterationStats st;
    st.iteration = iter;

    // (1) Policy evaluation: V <- dt r(s, pi(s)) + gamma V(f(s, pi(s))) on the state grid, V at the
    // off-grid next state by TT interpolation.
    // pi_{k-1} stays fixed during the backups: refined with the V it was built from.
    const tt::TensorTrain v_policy = res.value;
    const policy::Lookahead look = lookahead(v_policy);
    tt::TensorTrain v = res.value;
    long value_evals = 0;
    for (int b = 0; b < c.value_backups; ++b) {
      const tt::TensorTrain& v_old = v;
      auto bellman_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
        const tt::PointBatch x = sg.values(idx);
        tt::PointBatch u, xn;
        if (c.policy.refine)
          res.policy.act(idx, look, u);
        else
          res.policy.act(idx, u);
        Eigen::VectorXd r(idx.rows());
        skill.reward(x, u, r);
        skill.step(x, u, xn);
        out = dt * inv_scale * r + gamma * v_old.eval(sg, xn);
      };
      tt::CrossOptions o = c.value_cross;
      o.seed = derive_seed(c.seed, iter, 10 + b);
      o.parallel_black_box = true;
      tt::CrossResult cr = tt::cross(sg.sizes(), bellman_box, o, (c.warm_start && have_value_pivots) ? &value_pivots : nullptr);
      if (c.value_round > 0.0) cr.tt.round(c.value_round);
      value_evals += cr.stats.evaluations;
      st.value = cr.stats;
      value_pivots = std::move(cr.pivots);
      have_value_pivots = true;
      v = std::move(cr.tt);
    }
    st.value.evaluations = value_evals;
    st.value.ranks = v.ranks();
    res.value = std::move(v);

    // (2) Advantage A(s, a) = r(s, a) + gamma (V(f(s, a)) - V(s)) / dt on the state x action grid.
    {
      auto advantage_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
        tt::PointBatch x, u, xn;
        split(idx, x, u);
        Eigen::VectorXd r(idx.rows());
        skill.reward(x, u, r);
        skill.step(x, u, xn);
        out = inv_scale * r + (gamma / dt) * (res.value.eval(sg, xn) - res.value.eval(state_columns(idx, ds)));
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
    spdlog::info("{} ttpi it {}/{}: V rank {} ({} evals, {:.2f} s, err {:.2g}) A rank {} ({} evals, {:.2f} s, err {:.2g}); {:.2f} s; validation "
                 "success {:.3f}; ETA {:.0f} s",
                 skill.name(), iter, c.iterations, max_rank(st.value.ranks), st.value.evaluations, st.value.seconds, st.value.error_estimate,
                 max_rank(st.advantage.ranks), st.advantage.evaluations, st.advantage.seconds, st.advantage.error_estimate, st.seconds,
                 st.validation_success, st.seconds * (c.iterations - iter));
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
  res.seconds = since(t_start);
  long evals = 0;
  for (const auto& h : res.history) evals += h.value.evaluations + h.advantage.evaluations;
  spdlog::info("{} ttpi done: {} iterations{} in {:.1f} s, {} evaluations, model of iteration {}: V rank {}, A rank {}, validation success {:.3f}",
               skill.name(), res.iterations, res.stopped ? " (stopped early)" : "", res.seconds, evals, res.model_iteration,
               res.value.max_rank(), res.advantage.max_rank(), res.history[res.model_iteration].validation_success);
  return res;
}

}  // namespace lsp::trainer
