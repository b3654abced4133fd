#include "trainer/bench/value_check.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <spdlog/spdlog.h>

#include "trainer/bench/lattice_dp.hpp"
#include "trainer/ttpi/metrics.hpp"

namespace lsp::trainer::bench {
namespace {

void compare(const Eigen::VectorXd& v, const Eigen::VectorXd& ref, ValueCheck& out) {
  const double n = static_cast<double>(v.size());
  const double mv = v.mean(), mr = ref.mean();
  const Eigen::ArrayXd dv = v.array() - mv, dr = ref.array() - mr;
  const double cov = (dv * dr).sum() / n, var_v = dv.square().sum() / n, var_r = dr.square().sum() / n;
  out.corr = cov / std::sqrt(var_v * var_r);
  out.slope = cov / var_v;
  const double range = ref.maxCoeff() - ref.minCoeff();
  const Eigen::ArrayXd err = (v - ref).array().abs();
  out.mean_abs_err_frac = err.mean() / range;
  out.max_abs_err_frac = err.maxCoeff() / range;
  const Eigen::Index even = v.size() - v.size() % 2;
  out.vp_vs_reference = value_prediction(v.head(even), ref.head(even));
}

// The categorical columns: states/values base states drawn uniformly, each repeated with every value of
// the first categorical state axis.
void compare_categories(const skills::Skill& skill, const policy::PolicyFunction& pi, const policy::SkillModel& m, const ValueCheckConfig& c,
                        std::mt19937_64& rng, ValueCheck& out) {
  out.category_order = out.category_best = std::nan("");
  const tt::Grid& g = skill.state_grid();
  int axis = -1;
  for (int k = 0; k < g.dims() && axis < 0; ++k)
    if (g.axis(k).is_categorical()) axis = k;
  if (axis < 0) return;
  const int nv = g.axis(axis).size();
  const int bases = std::max(1, c.states / nv);
  const tt::PointBatch base = sample_states(g, bases, 1.0, rng);
  tt::PointBatch x(bases * nv, g.dims());
  for (int b = 0; b < bases; ++b)
    for (int v = 0; v < nv; ++v) {
      x.row(b * nv + v) = base.row(b);
      x(b * nv + v, axis) = g.axis(axis).node(v);
    }
  policy::RolloutConfig mc = c.success_rollout;
  mc.steps = c.mc_steps;
  const Eigen::VectorXd val = m.value_at(x);
  const Eigen::VectorXd ret = policy::rollout(skill, pi, x, mc).discounted_return;
  long pairs = 0, agree = 0, best = 0;
  const auto sign = [](double d) { return (d > 0.0) - (d < 0.0); };
  for (int b = 0; b < bases; ++b) {
    const int o = b * nv;
    Eigen::Index bv = 0, br = 0;
    val.segment(o, nv).maxCoeff(&bv);
    ret.segment(o, nv).maxCoeff(&br);
    best += bv == br;
    for (int i = 0; i < nv; ++i)
      for (int j = i + 1; j < nv; ++j, ++pairs) agree += sign(val(o + i) - val(o + j)) == sign(ret(o + i) - ret(o + j));
  }
  out.category_order = static_cast<double>(agree) / static_cast<double>(pairs);
  out.category_best = static_cast<double>(best) / static_cast<double>(bases);
}

}  // namespace

ValueCheck check_values(const policy::SkillModel& m, const ValueCheckConfig& c) {
  if (c.states < 2) throw std::invalid_argument("value check: states = " + std::to_string(c.states) + " must be >= 2");
  if (c.mc_steps < 1) throw std::invalid_argument("value check: mc_steps = " + std::to_string(c.mc_steps) + " must be >= 1");
  const skills::Skill& skill = *m.skill;
  const policy::PolicyFunction pi = m.policy_function();
  std::mt19937_64 rng(c.seed);
  ValueCheck out;
  out.states = c.states;
  LatticeDpConfig lc;
  lc.fixed_nodes = c.fixed_nodes;
  lc.max_states = c.max_lattice;
  lc.seed = c.seed;
  std::unique_ptr<LatticeDp> dp;
  std::string why;
  try {
    dp = std::make_unique<LatticeDp>(skill, lc);
  } catch (const LatticeUnavailable& e) {
    why = e.what();
  }
  if (dp) {
    std::uniform_int_distribution<std::int64_t> pick(0, dp->states() - 1);
    std::vector<std::int64_t> s(c.states);
    tt::PointBatch x(c.states, skill.state_grid().dims());
    Eigen::VectorXd ref(c.states);
    for (int p = 0; p < c.states; ++p) {
      s[p] = pick(rng);
      x.row(p) = dp->state(s[p]).transpose();
      ref(p) = dp->value(s[p]);
    }
    compare(m.value_at(x), ref, out);
    out.success_policy = policy::rollout(skill, pi, x, c.success_rollout).success_rate();
    tt::PointBatch fin(c.states, x.cols());
    for (int p = 0; p < c.states; ++p) {
      std::int64_t q = s[p];
      for (int t = 0; t < c.success_rollout.steps; ++t) q = dp->next(q);
      fin.row(p) = dp->state(q).transpose();
    }
    skills::BoolArray ok(c.states);
    skill.success(fin, ok);
    out.success_reference = ok.cast<double>().mean();
    compare_categories(skill, pi, m, c, rng, out);
    out.reference = "lattice DP (" + std::to_string(dp->states()) + " states, " + std::to_string(dp->sweeps()) + " sweeps)";
    return out;
  }
  spdlog::info("{}: no lattice DP ({}): Monte-Carlo returns of {} steps", skill.name(), why, c.mc_steps);
  const tt::PointBatch x = sample_states(skill.state_grid(), c.states, 1.0, rng);
  policy::RolloutConfig mc = c.success_rollout;
  mc.steps = c.mc_steps;
  compare(m.value_at(x), policy::rollout(skill, pi, x, mc).discounted_return, out);
  out.success_policy = policy::rollout(skill, pi, x, c.success_rollout).success_rate();
  out.success_reference = std::nan("");
  compare_categories(skill, pi, m, c, rng, out);
  out.reference = "Monte Carlo (" + std::to_string(c.mc_steps) + " steps)";
  return out;
}

}  // namespace lsp::trainer::bench
