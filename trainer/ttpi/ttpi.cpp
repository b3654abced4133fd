#include "trainer/ttpi/ttpi.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "common/tt/optimize.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/policy_evaluation.hpp"

namespace lsp::trainer {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void check_cross(const tt::CrossOptions& o, const std::string& name) { check_fields(tt::cross_option_fields(), o, "TtpiConfig." + name); }

int max_rank(const std::vector<int>& r) { return r.empty() ? 0 : *std::max_element(r.begin(), r.end()); }

tt::IndexBatch state_columns(const tt::IndexBatch& idx, int ds) { return idx.leftCols(ds); }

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
      F::boolean("rest_start", &C::rest_start),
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
  auto lookahead = [&](const tt::TensorTrain& v) { return policy::Lookahead{&skill, &v, {}}; };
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
  PolicyEvaluation evaluation(skill, random_nodes(sg, c.residual_points, rng));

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
  if (c.rest_start && gamma < 1.0) {
    // Every action node at every state the cross asks for, in chunks of states (pick: 729 actions).
    int na = 1;
    for (int n : ag.sizes()) na *= n;
    tt::IndexBatch all_actions(na, da);
    for (int j = 0; j < na; ++j)
      for (int k = da - 1, rem = j; k >= 0; rem /= ag.axis(k).size(), --k) all_actions(j, k) = rem % ag.axis(k).size();
    const tt::PointBatch actions = ag.values(all_actions);
    auto rest_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
      const tt::PointBatch x = sg.values(idx);
      const Eigen::Index chunk = std::max<Eigen::Index>(1, 65536 / na);
      for (Eigen::Index p0 = 0; p0 < x.rows(); p0 += chunk) {
        const Eigen::Index m = std::min<Eigen::Index>(chunk, x.rows() - p0);
        tt::PointBatch xs(m * na, ds), us(m * na, da);
        for (Eigen::Index p = 0; p < m; ++p) {
          xs.middleRows(p * na, na) = x.row(p0 + p).replicate(na, 1);
          us.middleRows(p * na, na) = actions;
        }
        Eigen::VectorXd r(m * na);
        skill.reward(xs, us, r);
        for (Eigen::Index p = 0; p < m; ++p) out(p0 + p) = r.segment(p * na, na).maxCoeff() / (1.0 - gamma);
      }
    };
    tt::CrossOptions o = c.value_cross;
    o.seed = derive_seed(c.seed, 0, 3);
    o.parallel_black_box = true;
    tt::CrossResult rv = tt::cross(sg.sizes(), rest_box, o);
    round_value(rv.tt, c.value_round, c.value_rank);
    it0.value = rv.stats;
    res.value = std::move(rv.tt);
  }
  res.policy_value = res.value;
  res.policy = policy::TtPolicy::from_advantage(res.advantage, sg, ag, c.policy);
  it0.value_error_bound = it0.bellman_residual = std::numeric_limits<double>::quiet_NaN();
  it0.validation_success = validate_policy();
  it0.seconds = since(t0);
  res.history.push_back(it0);
  spdlog::info("{} ttpi it 0/{}: reward cross rank {} ({} evals, {:.2f} s), scale {:.4g}; V_0 rank {} ({}); validation success {:.3f} ({:.1f} s)",
               skill.name(), c.iterations, max_rank(it0.advantage.ranks), it0.advantage.evaluations, it0.advantage.seconds,
               res.reward_scale, res.value.max_rank(), c.rest_start ? "resting forever" : "zero", it0.validation_success, it0.seconds);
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

  tt::CrossPivots advantage_pivots;
  bool have_advantage_pivots = false;
  // Policy evaluation of the policy refined with v_look (fixed during the backups), from v, into st's
  // value fields. `label` decorrelates the cross seeds.
  auto evaluate = [&](const tt::TensorTrain& v_look, tt::TensorTrain v, int max_backups, int k, int label, IterationStats& st) {
    EvaluationSettings s;
    s.max_backups = max_backups, s.steps = k, s.tolerance = c.evaluation_tolerance;
    s.cross = c.value_cross, s.value_round = c.value_round, s.value_rank = c.value_rank;
    s.warm_start = c.warm_start, s.seed = c.seed;
    const policy::Lookahead look = lookahead(v_look);
    EvaluationStats es;
    v = evaluation.run(res.policy, c.policy.refine ? &look : nullptr, std::move(v), s, label, es);
    st.value = es.cross;
    st.backups = es.backups;
    st.value_error_bound = es.error_bound;
    st.bellman_residual = es.bellman_residual;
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
    const int k_final = c.final_steps();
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
