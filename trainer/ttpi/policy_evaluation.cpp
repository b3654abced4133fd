#include "trainer/ttpi/policy_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"

namespace lsp::trainer {
namespace {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// a / b, b a range (>= 0): 0 when both vanish, infinity when only b does.
double fraction(double a, double b) {
  if (b > 0.0) return a / b;
  return a > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

}  // namespace

std::uint64_t derive_seed(std::uint64_t seed, int step, int stream) {
  return mix(mix(seed) ^ (static_cast<std::uint64_t>(step) << 8) ^ static_cast<std::uint64_t>(stream));
}

tt::IndexBatch random_nodes(const tt::Grid& grid, int n, std::mt19937_64& rng) {
  tt::IndexBatch idx(n, grid.dims());
  for (int j = 0; j < grid.dims(); ++j) {
    std::uniform_int_distribution<int> node(0, grid.axis(j).size() - 1);
    for (int p = 0; p < n; ++p) idx(p, j) = node(rng);
  }
  return idx;
}

void round_value(tt::TensorTrain& v, double rel_tol, int max_rank) {
  if (rel_tol > 0.0 || max_rank > 0) v.round(rel_tol, max_rank > 0 ? max_rank : std::numeric_limits<int>::max());
}

PolicyEvaluation::PolicyEvaluation(const skills::Skill& skill, tt::IndexBatch held) : skill_(skill), held_(std::move(held)) {
  const std::vector<int> sizes = skill.state_grid().sizes();
  if (held_.rows() < 1 || held_.cols() != static_cast<Eigen::Index>(sizes.size()))
    throw std::invalid_argument("PolicyEvaluation: held-out states must be a non-empty batch of " + std::to_string(sizes.size()) + " columns");
  stride_.assign(sizes.size(), 1);
  for (int k = static_cast<int>(sizes.size()) - 2; k >= 0; --k) stride_[k] = stride_[k + 1] * static_cast<std::uint64_t>(sizes[k + 1]);
}

void PolicyEvaluation::roll(const tt::IndexBatch& idx, int k, Eigen::Ref<Eigen::VectorXd> reward, tt::PointBatch& x_k) const {
  const policy::TtPolicy& pi = *policy_;
  const double gamma = skill_.gamma();
  tt::PointBatch u, x = skill_.state_grid().values(idx), xn;
  Eigen::VectorXd r(idx.rows());
  look_ ? pi.act(idx, *look_, u) : pi.act(idx, u);
  skill_.reward(x, u, r);
  skill_.step(x, u, xn);
  reward = r;
  x.swap(xn);
  double discount = gamma;
  for (int t = 1; t < k; ++t) {
    look_ ? pi.act(x, *look_, u) : pi.act(x, u);
    skill_.reward(x, u, r);
    skill_.step(x, u, xn);
    reward += discount * r;
    discount *= gamma;
    x.swap(xn);
  }
  x_k = std::move(x);
}

void PolicyEvaluation::cached_roll(const tt::IndexBatch& idx, int k, Eigen::Ref<Eigen::VectorXd> reward, tt::PointBatch& x_k) {
  const Eigen::Index n = idx.rows(), d = idx.cols();
  std::vector<std::uint64_t> key(n);
  std::vector<std::int64_t> at(n, -1);
  std::vector<Eigen::Index> miss;
  for (Eigen::Index p = 0; p < n; ++p) {
    std::uint64_t f = 0;
    for (Eigen::Index j = 0; j < d; ++j) f += stride_[j] * static_cast<std::uint64_t>(idx(p, j));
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
  if (mi.rows() > 0) roll(mi, k, mr, mx);
  x_k.resize(n, d);
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t j = 0; j < miss.size(); ++j) {
    const auto ins = row_.emplace(key[miss[j]], static_cast<std::int64_t>(reward_.size()));
    if (ins.second) {
      reward_.push_back(mr(static_cast<Eigen::Index>(j)));
      for (Eigen::Index c = 0; c < d; ++c) next_.push_back(mx(static_cast<Eigen::Index>(j), c));
    }
  }
  for (Eigen::Index p = 0; p < n; ++p) {
    const std::int64_t q = at[p] >= 0 ? at[p] : row_.at(key[p]);
    reward(p) = reward_[static_cast<std::size_t>(q)];
    for (Eigen::Index c = 0; c < d; ++c) x_k(p, c) = next_[static_cast<std::size_t>(q * d + c)];
  }
}

tt::TensorTrain PolicyEvaluation::run(const policy::TtPolicy& policy, const policy::Lookahead* look, tt::TensorTrain v, const EvaluationSettings& s,
                                      int label, EvaluationStats& st) {
  check_range("EvaluationSettings.max_backups", s.max_backups, 1, std::numeric_limits<int>::max());
  check_range("EvaluationSettings.steps", s.steps, 1, std::numeric_limits<int>::max());
  check_range("EvaluationSettings.tolerance", s.tolerance, 0.0, 1.0, false, true);
  const auto t0 = std::chrono::steady_clock::now();
  const tt::Grid& sg = skill_.state_grid();
  const int k = s.steps;
  const double gamma = skill_.gamma(), gk = std::pow(gamma, k);
  policy_ = &policy;
  look_ = look;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    row_.clear();
    reward_.clear();
    next_.clear();
  }
  Eigen::VectorXd v_held = v.eval(held_);
  std::vector<double> deltas;
  // Progress every 10 s, with an ETA from the bound's recent rate of decrease.
  auto last_log = t0;
  auto log_progress = [&](int b, double bound) {
    const std::vector<double>& d = deltas;
    const auto now = std::chrono::steady_clock::now();
    if (s.max_backups == 1 || now - last_log < std::chrono::seconds(10)) return;
    last_log = now;
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const int w = std::min(b, 10);
    const double rate = (w > 0 && d[b - w] > 0.0 && d[b] > 0.0) ? std::pow(d[b] / d[b - w], 1.0 / w) : 1.0;
    double eta = std::numeric_limits<double>::quiet_NaN();
    if (s.tolerance > 0.0 && rate < 1.0) {
      const double more = std::min(std::log(s.tolerance / bound) / std::log(rate), static_cast<double>(s.max_backups - b - 1));
      eta = more * elapsed / (b + 1);
    }
    const std::string eta_text = std::isfinite(eta) ? fmt::format("ETA {:.0f} s", eta) : "ETA unknown (the bound is not shrinking yet)";
    spdlog::info("{} evaluation: backup {}/{}, error bound {:.3g} of V's range (tolerance {:.3g}); {:.0f} s; {}", skill_.name(), b + 1,
                 s.max_backups, bound, s.tolerance, elapsed, eta_text);
  };
  long evaluations = 0;
  st = EvaluationStats{};
  for (int b = 0; b < s.max_backups; ++b) {
    const tt::TensorTrain& v_old = v;
    auto bellman_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> out) {
      tt::PointBatch x_k;
      cached_roll(idx, k, out, x_k);
      out += gk * v_old.eval(sg, x_k);
    };
    tt::CrossOptions o = s.cross;
    o.seed = derive_seed(s.seed, label, 10 + b);
    o.parallel_black_box = true;
    tt::CrossResult cr = tt::cross(sg.sizes(), bellman_box, o, (s.warm_start && have_pivots_) ? &pivots_ : nullptr);
    round_value(cr.tt, s.value_round, s.value_rank);
    evaluations += cr.stats.evaluations;
    st.cross = cr.stats;
    pivots_ = std::move(cr.pivots);
    have_pivots_ = true;
    v = std::move(cr.tt);
    // |V_new - V^pi| <= gamma^k / (1 - gamma^k) |T^k V_old - V_old| (T^k a gamma^k-contraction in the
    // max norm), V_new ~= T^k V_old up to the cross error; measured on the held-out states.
    const Eigen::VectorXd v_new = v.eval(held_);
    const double range = v_new.maxCoeff() - v_new.minCoeff();
    const double delta = (v_new - v_held).cwiseAbs().maxCoeff();
    deltas.push_back(delta);
    st.error_bound = fraction(gk / (1.0 - gk) * delta, range);
    st.backups = b + 1;
    v_held = v_new;
    spdlog::debug("{} evaluation {} backup {}: V rank {} ({} evals, err {:.2g}), error bound {:.3g} of the range {:.4g}", skill_.name(), label, b + 1,
                  v.max_rank(), cr.stats.evaluations, cr.stats.error_estimate, st.error_bound, range);
    if (s.tolerance > 0.0 && st.error_bound <= s.tolerance) break;
    log_progress(b, st.error_bound);
    // Without cross errors the change shrinks by gamma^k per backup; when it has not shrunk over
    // `window` backups (expected: a factor gamma^(k window) <= 0.82) it is the cross's noise,
    // which further backups do not remove.
    const int window = std::max(1, static_cast<int>(std::ceil(20.0 / k)));
    if (s.tolerance > 0.0 && b >= window && delta >= deltas[b - window]) {
      spdlog::debug("{} evaluation {}: stagnates at the cross noise floor after {} backups", skill_.name(), label, b + 1);
      break;
    }
  }
  if (s.tolerance > 0.0 && st.error_bound > s.tolerance)
    spdlog::warn("{} evaluation {}: the error bound is {:.3g} of V's range after {} backups, above the tolerance {:.3g} ({})", skill_.name(),
                 label, st.error_bound, st.backups, s.tolerance, st.backups == s.max_backups ? "the most backups" : "the change stopped shrinking");
  st.cross.evaluations = evaluations;
  st.cross.ranks = v.ranks();
  Eigen::VectorXd one_step(held_.rows());
  tt::PointBatch x1;
  roll(held_, 1, one_step, x1);
  one_step += gamma * v.eval(sg, x1);
  st.bellman_residual = fraction((v_held - one_step).cwiseAbs().maxCoeff(), v_held.maxCoeff() - v_held.minCoeff());
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    row_.clear();
    reward_ = {};
    next_ = {};
  }
  policy_ = nullptr;
  look_ = nullptr;
  return v;
}

}  // namespace lsp::trainer
