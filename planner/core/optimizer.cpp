#include "planner/core/optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "common/base/config_fields.hpp"
#include "common/base/text.hpp"
#include "common/tt/cross.hpp"
#include "common/tt/optimize.hpp"

namespace lsp::planner {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void check_variables(const std::vector<Variable>& vars) {
  for (const auto& v : vars) {
    if (v.categorical && v.values.empty()) throw std::invalid_argument("variable " + v.name + ": categorical with no values");
    if (!v.categorical && !(v.lo <= v.hi)) throw std::invalid_argument("variable " + v.name + ": needs lo <= hi");
  }
}

// Uniform sample of every variable into row p of z.
void sample_uniform(const std::vector<Variable>& vars, tt::PointBatch& z, Eigen::Index p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (std::size_t j = 0; j < vars.size(); ++j) {
    const Variable& v = vars[j];
    if (v.categorical) {
      const std::size_t i = std::min(v.values.size() - 1, static_cast<std::size_t>(u01(rng) * v.values.size()));
      z(p, j) = v.values[i];
    } else {
      z(p, j) = v.lo + (v.hi - v.lo) * u01(rng);
    }
  }
}

int category_of(const Variable& v, double value) {
  int best = 0;
  double bd = 1e300;
  for (std::size_t i = 0; i < v.values.size(); ++i) {
    const double d = std::abs(v.values[i] - value);
    if (d < bd) bd = d, best = static_cast<int>(i);
  }
  return best;
}

}  // namespace

CemRun::CemRun(BatchObjective& f, const CemConfig& cfg, std::mt19937_64 rng, const Eigen::VectorXd* mu0, const Eigen::VectorXd* sigma0)
    : f_(&f), cfg_(cfg), rng_(rng) {
  const auto& vars = f.variables();
  check_variables(vars);
  nv_ = static_cast<int>(vars.size());
  n_ = cfg.population;
  ne_ = std::max(1, static_cast<int>(std::ceil(cfg.elite_fraction * n_)));
  res_.z = Eigen::VectorXd::Zero(nv_);
  z_.resize(n_, nv_);
  J_.resize(n_);
  order_.resize(n_);
  mu_ = Eigen::VectorXd::Zero(nv_), sigma_ = Eigen::VectorXd::Zero(nv_);
  prob_.resize(nv_);
  for (int j = 0; j < nv_; ++j)
    if (vars[j].categorical) prob_[j].assign(vars[j].values.size(), 1.0 / vars[j].values.size());
  gaussian_ = mu0 != nullptr;
  if (gaussian_) mu_ = *mu0, sigma_ = *sigma0;
}

void CemRun::set_population(int n) {
  n_ = n;
  ne_ = std::max(1, static_cast<int>(std::ceil(cfg_.elite_fraction * n_)));
  z_.conservativeResize(n_, nv_);
  J_.conservativeResize(n_);
  order_.resize(n_);
}

void CemRun::enter_convergence_phase() {
  converging_ = true;
  if (cfg_.converge_population > 0 && cfg_.converge_population < n_) set_population(cfg_.converge_population);
}

const OptimizerResult& CemRun::run(const Enough& enough) {
  const auto t0 = Clock::now();
  const auto& vars = f_->variables();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  if (paused_ && !converging_ && !finished_) enter_convergence_phase();
  bool paused = false;
  while (!finished_ && !paused) {
    for (int p = kept_; p < n_; ++p) {
      if (!gaussian_) {
        sample_uniform(vars, z_, p, rng_);
        continue;
      }
      for (int j = 0; j < nv_; ++j) {
        const Variable& v = vars[j];
        if (v.categorical) {
          double r = u01(rng_), acc = 0.0;
          std::size_t i = 0;
          for (; i + 1 < prob_[j].size(); ++i) {
            acc += prob_[j][i];
            if (r < acc) break;
          }
          z_(p, j) = v.values[i];
        } else {
          z_(p, j) = std::clamp(mu_(j) + sigma_(j) * normal(rng_), v.lo, v.hi);
        }
      }
    }
    // A variable-free skeleton still has one objective value (rows are identical).
    if (kept_ == 0) {
      f_->evaluate(z_, J_);
    } else {
      const tt::PointBatch fresh = z_.bottomRows(n_ - kept_);
      f_->evaluate(fresh, J_.tail(n_ - kept_));
    }
    res_.evaluations += n_ - kept_;
    const int h = res_.iterations++;
    std::iota(order_.begin(), order_.end(), 0);
    // Ties broken by index so that results do not depend on the sort implementation.
    std::partial_sort(order_.begin(), order_.begin() + ne_, order_.end(),
                      [&](int a, int b) { return J_(a) > J_(b) || (J_(a) == J_(b) && a < b); });
    const double before = res_.objective;
    if (J_(order_[0]) > res_.objective) {
      res_.objective = J_(order_[0]);
      res_.z = z_.row(order_[0]).transpose();
      // The pause is decided here, but the generation's statistics are still updated below, so that a
      // resumed run continues exactly as an uninterrupted one.
      paused = enough && enough(res_.z);
    }
    if (nv_ == 0) {
      finished_ = true;
      break;
    }
    // Elite statistics.
    for (int j = 0; j < nv_; ++j) {
      const Variable& v = vars[j];
      if (v.categorical) {
        std::fill(prob_[j].begin(), prob_[j].end(), 0.0);
        for (int e = 0; e < ne_; ++e) prob_[j][category_of(v, z_(order_[e], j))] += 1.0 / ne_;
      } else {
        double m = 0.0;
        for (int e = 0; e < ne_; ++e) m += z_(order_[e], j);
        m /= ne_;
        double s2 = 0.0;
        for (int e = 0; e < ne_; ++e) s2 += (z_(order_[e], j) - m) * (z_(order_[e], j) - m);
        mu_(j) = m;
        sigma_(j) = std::max(std::sqrt(s2 / ne_), cfg_.min_std_fraction * (v.hi - v.lo));
      }
    }
    gaussian_ = true;
    if (converging_ && cfg_.converge_keep_elites && ne_ < n_) {
      // The elites move to the front, in rank order; the rest of the next generation is sampled.
      tt::PointBatch elites(ne_, nv_);
      Eigen::VectorXd elite_j(ne_);
      for (int e = 0; e < ne_; ++e) elites.row(e) = z_.row(order_[e]), elite_j(e) = J_(order_[e]);
      z_.topRows(ne_) = elites;
      J_.head(ne_) = elite_j;
      kept_ = ne_;
    }
    if (h > 0 && res_.objective - before < cfg_.tolerance) {
      if (++flat_ >= cfg_.patience) finished_ = true;
    } else {
      flat_ = 0;
    }
    if (res_.iterations >= cfg_.max_iterations) finished_ = true;
  }
  paused_ = paused_ || paused;
  res_.seconds += since(t0);
  return res_;
}

namespace {

// Each config struct's fields, once: the registry reads options with them, the constructors check them.
const std::vector<ConfigField<CemConfig>>& cem_fields() {
  using F = ConfigField<CemConfig>;
  static const std::vector<F> f = {F::integer("population", &CemConfig::population, 2, 1e7),
                                   F::number("elite_fraction", &CemConfig::elite_fraction, 0, 1, true),
                                   F::integer("max_iterations", &CemConfig::max_iterations, 1, 1e6),
                                   F::number("tolerance", &CemConfig::tolerance, 0, 1e300),
                                   F::integer("patience", &CemConfig::patience, 1, 1e6),
                                   F::number("min_std_fraction", &CemConfig::min_std_fraction, 0, 0.999),
                                   F::integer("converge_population", &CemConfig::converge_population, 0, 1e7),
                                   F::boolean("converge_keep_elites", &CemConfig::converge_keep_elites)};
  return f;
}

const std::vector<ConfigField<ShootingConfig>>& shooting_fields() {
  using F = ConfigField<ShootingConfig>;
  static const std::vector<F> f = {F::integer("samples", &ShootingConfig::samples, 1, 1e9), F::integer("batch", &ShootingConfig::batch, 1, 1e7)};
  return f;
}

const std::vector<ConfigField<TtgoConfig>>& ttgo_fields() {
  using F = ConfigField<TtgoConfig>;
  static const std::vector<F> f = {F::integer("nodes", &TtgoConfig::nodes, 2, 1e4),
                                   F::integer("rmax", &TtgoConfig::rmax, 1, 1e4),
                                   F::number("eps", &TtgoConfig::eps, 0, 1, true),
                                   F::integer("max_sweeps", &TtgoConfig::max_sweeps, 1, 1e4),
                                   F::integer("top_k", &TtgoConfig::top_k, 1, 1e6),
                                   F::integer("samples", &TtgoConfig::samples, 0, 1e7),
                                   F::number("alpha", &TtgoConfig::alpha, 0, 1, false, true),
                                   F::integer("refine_iterations", &TtgoConfig::refine_iterations, 0, 1e6),
                                   F::integer("refine_population", &TtgoConfig::refine_population, 2, 1e7)};
  return f;
}

}  // namespace

CemMd::CemMd(CemConfig config) : config_(config) {
  check_fields(cem_fields(), config_, "cem-md");
  if (config_.converge_population > config_.population)
    throw std::invalid_argument(outside_message("cem-md.converge_population", config_.converge_population, 0, config_.population) + " (the population)");
}

OptimizerResult CemMd::optimize(BatchObjective& f, std::uint64_t seed) const { return CemRun(f, config_, std::mt19937_64(seed)).run(); }

RandomShooting::RandomShooting(ShootingConfig config) : config_(config) { check_fields(shooting_fields(), config_, "shooting"); }

OptimizerResult RandomShooting::optimize(BatchObjective& f, std::uint64_t seed) const {
  const auto t0 = Clock::now();
  const auto& vars = f.variables();
  check_variables(vars);
  std::mt19937_64 rng(seed);
  OptimizerResult res;
  res.z = Eigen::VectorXd::Zero(vars.size());
  const int b = std::min(config_.batch, config_.samples);
  tt::PointBatch z(b, vars.size());
  Eigen::VectorXd J(b);
  for (int done = 0; done < config_.samples; done += b) {
    for (int p = 0; p < b; ++p) sample_uniform(vars, z, p, rng);
    f.evaluate(z, J);
    res.evaluations += b;
    ++res.iterations;
    Eigen::Index best;
    const double m = J.maxCoeff(&best);
    if (m > res.objective) res.objective = m, res.z = z.row(best).transpose();
  }
  res.seconds = since(t0);
  return res;
}

Ttgo::Ttgo(TtgoConfig config) : config_(config) { check_fields(ttgo_fields(), config_, "ttgo"); }

OptimizerResult Ttgo::optimize(BatchObjective& f, std::uint64_t seed) const {
  const auto t0 = Clock::now();
  const auto& vars = f.variables();
  check_variables(vars);
  const int nv = static_cast<int>(vars.size());
  OptimizerResult res;
  if (nv == 0) {
    tt::PointBatch z(1, 0);
    Eigen::VectorXd J(1);
    f.evaluate(z, J);
    res.z = Eigen::VectorXd::Zero(0);
    res.objective = J(0);
    res.evaluations = 1;
    res.seconds = since(t0);
    return res;
  }
  // Nodes per variable.
  std::vector<std::vector<double>> nodes(nv);
  std::vector<int> sizes(nv);
  for (int j = 0; j < nv; ++j) {
    const Variable& v = vars[j];
    if (v.categorical) {
      nodes[j] = v.values;
    } else if (v.lo == v.hi) {
      nodes[j] = {v.lo};
    } else {
      for (int i = 0; i < config_.nodes; ++i) nodes[j].push_back(v.lo + (v.hi - v.lo) * i / (config_.nodes - 1));
    }
    sizes[j] = static_cast<int>(nodes[j].size());
  }
  // A TT mode of size 1 is legal for cross; the black box maps indices to values.
  tt::PointBatch zb;
  auto to_points = [&](const tt::IndexBatch& idx, tt::PointBatch& z) {
    z.resize(idx.rows(), nv);
    for (Eigen::Index p = 0; p < idx.rows(); ++p)
      for (int j = 0; j < nv; ++j) z(p, j) = nodes[j][idx(p, j)];
  };
  long evals = 0;
  tt::BatchFunction black_box = [&](const tt::IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> values) {
    to_points(idx, zb);
    f.evaluate(zb, values);
    evals += idx.rows();
  };
  tt::CrossOptions co;
  co.rmax = config_.rmax;
  co.eps = config_.eps;
  co.max_sweeps = config_.max_sweeps;
  co.seed = seed;
  tt::CrossResult cr = tt::cross(sizes, black_box, co);
  res.approximation_seconds = since(t0);
  const auto t1 = Clock::now();

  // Candidates: the top-k beam of the positively shifted TT, and prioritised samples from it.
  const double shift = tt::positive_shift(cr.tt);
  tt::TensorTrain shifted = cr.tt + tt::TensorTrain::constant(cr.tt.sizes(), shift);
  tt::TopKConfig kc;
  kc.k = config_.top_k;
  const tt::TopKResult top = tt::top_k(shifted, kc);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  tt::IndexBatch cand = top.candidates;
  if (config_.samples > 0) {
    tt::SampleConfig sc;
    sc.alpha = config_.alpha;
    const tt::IndexBatch s = tt::sample_prioritized(shifted, config_.samples, sc, rng);
    tt::IndexBatch all(cand.rows() + s.rows(), nv);
    all << cand, s;
    cand = all;
  }
  tt::PointBatch zc;
  to_points(cand, zc);
  Eigen::VectorXd Jc(zc.rows());
  f.evaluate(zc, Jc);
  evals += zc.rows();
  Eigen::Index best;
  res.objective = Jc.maxCoeff(&best);
  res.z = zc.row(best).transpose();

  // Local refinement: a CEM started at the best candidate with a node-spacing std (categorical
  // variables restart from their own distribution but are almost always kept by the elites).
  if (config_.refine_iterations > 0) {
    Eigen::VectorXd mu = res.z, sigma(nv);
    for (int j = 0; j < nv; ++j) {
      const Variable& v = vars[j];
      sigma(j) = v.categorical ? 0.0 : config_.refine_std_nodes * (v.hi - v.lo) / std::max(1, config_.nodes - 1);
    }
    CemConfig cfg;
    cfg.population = config_.refine_population;
    cfg.max_iterations = config_.refine_iterations;
    // Categorical variables stay at the best candidate's values: restrict them.
    std::vector<Variable> fixed = vars;
    for (int j = 0; j < nv; ++j)
      if (fixed[j].categorical) fixed[j].values = {res.z(j)};
    FunctionObjective local(fixed, [&](const tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) { f.evaluate(z, J); });
    const OptimizerResult r = CemRun(local, cfg, rng, &mu, &sigma).run();
    evals += r.evaluations;
    res.iterations = r.iterations;
    if (r.objective > res.objective) res.objective = r.objective, res.z = r.z;
  }
  res.evaluations = evals;
  res.inference_seconds = since(t1);
  res.seconds = since(t0);
  return res;
}

namespace {

// A run of an optimiser that cannot pause: the first run() optimises to the end.
class CompletedRun final : public OptimizerRun {
 public:
  CompletedRun(const Optimizer& o, BatchObjective& f, std::uint64_t seed) : o_(o), f_(f), seed_(seed) {}
  const OptimizerResult& run(const Enough&) override {
    if (!finished_) res_ = o_.optimize(f_, seed_), finished_ = true;
    return res_;
  }
  bool finished() const override { return finished_; }
  const OptimizerResult& result() const override { return res_; }

 private:
  const Optimizer& o_;
  BatchObjective& f_;
  std::uint64_t seed_;
  OptimizerResult res_;
  bool finished_ = false;
};

// The registry: one entry per optimiser, its name and the factory that reads its config fields.
struct Entry {
  std::string name;
  std::function<std::unique_ptr<Optimizer>(const nlohmann::json& o, const std::string& name)> make;
};

const std::vector<Entry>& optimizer_entries() {
  static const std::vector<Entry> entries = {
      {"cem-md", [](const nlohmann::json& o, const std::string& name) -> std::unique_ptr<Optimizer> {
         return std::make_unique<CemMd>(read_fields(cem_fields(), o, name, CemConfig{}));
       }},
      {"shooting", [](const nlohmann::json& o, const std::string& name) -> std::unique_ptr<Optimizer> {
         return std::make_unique<RandomShooting>(read_fields(shooting_fields(), o, name, ShootingConfig{}));
       }},
      {"ttgo", [](const nlohmann::json& o, const std::string& name) -> std::unique_ptr<Optimizer> {
         return std::make_unique<Ttgo>(read_fields(ttgo_fields(), o, name, TtgoConfig{}));
       }}};
  return entries;
}

}  // namespace

std::unique_ptr<OptimizerRun> Optimizer::start(BatchObjective& f, std::uint64_t seed) const {
  return std::make_unique<CompletedRun>(*this, f, seed);
}

std::unique_ptr<OptimizerRun> CemMd::start(BatchObjective& f, std::uint64_t seed) const {
  return std::make_unique<CemRun>(f, config_, std::mt19937_64(seed));
}

const std::vector<std::string>& optimizer_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Entry& e : optimizer_entries()) n.push_back(e.name);
    return n;
  }();
  return names;
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& name, const nlohmann::json& o) {
  if (!o.is_object()) throw std::invalid_argument(name + ": options must be a JSON object");
  for (const Entry& e : optimizer_entries())
    if (e.name == name) return e.make(o, name);
  std::string allowed;
  for (const auto& n : optimizer_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("optimizer: unknown '" + name + "'; allowed: " + allowed);
}

}  // namespace lsp::planner
