#include "trainer/ttpi/metrics.hpp"

#include "common/base/angles.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace lsp::trainer {
namespace {

int sign(double v) { return (v > 0.0) - (v < 0.0); }

// The starts and the pair states of an evaluation, in this order from one stream.
std::pair<tt::PointBatch, tt::PointBatch> evaluation_states(const tt::Grid& grid, const EvalConfig& c) {
  std::mt19937_64 rng(c.seed);
  tt::PointBatch starts = sample_states(grid, c.starts, c.start_fraction, rng);
  tt::PointBatch pairs = sample_states(grid, 2 * c.pairs, c.pair_fraction, rng);
  return {std::move(starts), std::move(pairs)};
}

}  // namespace

tt::PointBatch sample_states(const tt::Grid& grid, int n, double fraction, std::mt19937_64& rng) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("sample_states: fraction = " + std::to_string(fraction) + " is out of range; allowed (0, 1]");
  if (n < 0) throw std::invalid_argument("sample_states: n = " + std::to_string(n) + " must be >= 0");
  tt::PointBatch x(n, grid.dims());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int p = 0; p < n; ++p) {
    for (int k = 0; k < grid.dims(); ++k) {
      const tt::Axis& a = grid.axis(k);
      const double z = unit(rng);
      if (a.is_categorical()) {
        x(p, k) = a.node(std::min(a.size() - 1, static_cast<int>(z * a.size())));
      } else {
        const double mid = 0.5 * (a.lo() + a.hi()), half = 0.5 * fraction * (a.hi() - a.lo());
        x(p, k) = mid + (2.0 * z - 1.0) * half;
      }
    }
  }
  return x;
}

Spread spread_of(Eigen::VectorXd v) {
  Spread s;
  const Eigen::Index n = v.size();
  if (n == 0) return s;
  std::sort(v.data(), v.data() + n);
  const auto rank = [&](double q) { return v(std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::ceil(q * n)) - 1, 0, n - 1)); };
  s.median = rank(0.5), s.p90 = rank(0.9), s.max = v(n - 1);
  return s;
}

void write_final_errors(const EvalResult& e, nlohmann::json& j) {
  const auto spread = [](const Spread& s, double unit) { return nlohmann::json{{"median", s.median * unit}, {"p90", s.p90 * unit}, {"max", s.max * unit}}; };
  j["final_position_error_m"] = spread(e.final_position_error, 1.0);
  j["final_orientation_error_deg"] = spread(e.final_orientation_error, 180.0 / kPi);
}

std::string final_errors_text(const EvalResult& e) {
  const Spread& p = e.final_position_error;
  const Spread& o = e.final_orientation_error;
  const double deg = 180.0 / kPi;
  char buf[160];
  std::snprintf(buf, sizeof buf, "final error median/p90/max: position %.1f/%.1f/%.1f mm, orientation %.2f/%.2f/%.2f deg",
                1e3 * p.median, 1e3 * p.p90, 1e3 * p.max, deg * o.median, deg * o.p90, deg * o.max);
  return buf;
}

const std::vector<ConfigField<EvalConfig>>& eval_fields() {
  using F = ConfigField<EvalConfig>;
  static const std::vector<F> f = {F::integer("starts", &EvalConfig::starts, 0, 1e7), F::integer("pairs", &EvalConfig::pairs, 0, 1e7),
                                   F::number("start_fraction", &EvalConfig::start_fraction, 0.0, 1.0, true),
                                   F::number("pair_fraction", &EvalConfig::pair_fraction, 0.0, 1.0, true)};
  return f;
}

void validate(const EvalConfig& c) { check_fields(eval_fields(), c, "EvalConfig"); }

tt::PointBatch evaluation_pairs(const tt::Grid& grid, const EvalConfig& c) {
  validate(c);
  return evaluation_states(grid, c).second;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double value_prediction(const Eigen::VectorXd& values, const Eigen::VectorXd& returns) {
  if (values.size() != returns.size() || values.size() % 2 != 0)
    throw std::invalid_argument("value_prediction: need equally many values and returns, an even number (got " +
                                std::to_string(values.size()) + " and " + std::to_string(returns.size()) + ")");
  const Eigen::Index pairs = values.size() / 2;
  if (pairs == 0) return 0.0;
  Eigen::Index agree = 0;
  for (Eigen::Index p = 0; p < pairs; ++p)
    agree += sign(values(2 * p) - values(2 * p + 1)) == sign(returns(2 * p) - returns(2 * p + 1));
  return static_cast<double>(agree) / static_cast<double>(pairs);
}

EvalResult evaluate(const skills::Skill& skill, const policy::PolicyFunction& policy, const ValueFunction& value, const EvalConfig& c) {
  validate(c);
  const auto t0 = std::chrono::steady_clock::now();
  const auto [starts, pair_states] = evaluation_states(skill.state_grid(), c);
  EvalResult out;
  out.starts = c.starts;
  out.pairs = c.pairs;
  if (c.starts > 0) {
    const policy::RolloutResult r = policy::rollout(skill, policy, starts, c.rollout);
    out.success_rate = r.success_rate();
    out.mean_return = r.discounted_return.mean();
    Eigen::VectorXd pos(r.final_state.rows()), ori(r.final_state.rows());
    skill.goal_errors(r.final_state, pos, ori);
    out.final_position_error = spread_of(std::move(pos));
    out.final_orientation_error = spread_of(std::move(ori));
    const Eigen::Index failed = r.success.size() - r.success.count();
    out.failed_starts.resize(failed, starts.cols());
    out.failed_finals.resize(failed, starts.cols());
    for (Eigen::Index p = 0, j = 0; p < r.success.size(); ++p)
      if (!r.success(p)) {
        out.failed_starts.row(j) = starts.row(p);
        out.failed_finals.row(j++) = r.final_state.row(p);
      }
  }
  if (c.pairs > 0) {
    const policy::RolloutResult r = policy::rollout(skill, policy, pair_states, c.rollout);
    out.value_prediction = value_prediction(value(pair_states), r.discounted_return);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

EvalResult evaluate(const skills::Skill& skill, const policy::PolicyFunction& policy, const tt::TensorTrain& value, const EvalConfig& c) {
  const tt::Grid& grid = skill.state_grid();
  return evaluate(skill, policy, [&](const tt::PointBatch& x) { return value.eval(grid, x); }, c);
}

}  // namespace lsp::trainer
