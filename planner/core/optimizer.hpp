#pragma once
// Subgoal optimisers behind one interface (paper Table II): CEM-MD (Alg. 1), random shooting and TTGO
// (TT-cross of the objective over its discretised variables, then top-k / prioritised sampling and
// local refinement). All maximise a BatchObjective and take every random choice from a seed.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planner/core/batch_objective.hpp"

namespace lsp::planner {

struct OptimizerResult {
  /// Best decision vector found (variables().size() entries) and its objective.
  Eigen::VectorXd z;
  double objective = -1e300;
  /// Generations (CEM), batches (shooting) or refinement generations (TTGO).
  int iterations = 0;
  /// Points passed to the objective.
  long evaluations = 0;
  /// Wall-clock time, s; TTGO splits it into the TT-cross (approximation) and the rest (inference).
  double seconds = 0.0;
  double approximation_seconds = 0.0;
  double inference_seconds = 0.0;
};

/// A started optimisation: run() iterates until it finishes or, for an optimiser that can pause,
/// until `enough` accepts a new best sample; calling run() again resumes it. Resumed to the end, a run
/// gives exactly Optimizer::optimize's result.
class OptimizerRun {
 public:
  /// Called with the best decision vector whenever it improves; true pauses the run.
  using Enough = std::function<bool(const Eigen::VectorXd& z)>;
  virtual ~OptimizerRun() = default;
  /// Runs until paused or finished; returns the result so far (seconds accumulate over calls).
  virtual const OptimizerResult& run(const Enough& enough = {}) = 0;
  virtual bool finished() const = 0;
  virtual const OptimizerResult& result() const = 0;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  /// Maximises f. Deterministic for a given seed (and, for TTGO, independent of the thread count).
  virtual OptimizerResult optimize(BatchObjective& f, std::uint64_t seed) const = 0;
  /// Starts an optimisation of f (which must outlive the run). By default the run cannot pause: its
  /// first run() is optimize(); CEM-MD pauses and resumes.
  virtual std::unique_ptr<OptimizerRun> start(BatchObjective& f, std::uint64_t seed) const;
};

struct CemConfig {
  /// Population per generation C (paper: 1000); >= 2.
  int population = 1000;
  /// Elite fraction p (paper: 0.3); in (0, 1].
  double elite_fraction = 0.3;
  /// Maximum generations H (paper: 300); >= 1.
  int max_iterations = 300;
  /// Early stop when the best objective improved by less than this (paper: 1e-3) ...
  double tolerance = 1e-3;
  /// ... over this many consecutive generations; >= 1. (Flat generations happen by chance while the
  /// elite set reshuffles; measured on 10 random targets per domain, patience 3 left 2 of 30 runs
  /// stalled at final errors of 0.03, patience 5 none above 2e-4, at about the same time.)
  int patience = 5;
  /// Floor of the Gaussian standard deviation as a fraction of the variable's range; [0, 1).
  double min_std_fraction = 1e-4;
  /// The convergence phase of a run that paused (CemRun: its best sample reached what the caller
  /// needed) and is resumed: the population per generation from then on; 0 keeps `population`;
  /// [0, population]. The distribution is already narrow there, so far fewer samples refine it
  /// (a departure from the paper's fixed C; measured in docs/decisions/plan-speed.md).
  int converge_population = 100;
  /// In the convergence phase, each generation keeps the previous generation's elites (their
  /// objective is known) and samples and evaluates only the rest of the population.
  bool converge_keep_elites = true;
};

/// CEM-MD (paper Alg. 1): a diagonal Gaussian over the continuous variables (independent per
/// variable: the subgoal coordinates are few and the elite set of 300 estimates a diagonal well, a full
/// covariance would add O(n^2) parameters for little gain), samples clipped to the bounds, and one
/// categorical distribution per discrete variable, p <- elite frequencies. Generation 0 samples
/// uniformly (the paper's initial mu, Sigma, p from uniform samples). Returns the best sample seen
/// (Alg. 1 line 18 draws one last sample from the final distribution; the best seen is never worse).
class CemMd final : public Optimizer {
 public:
  explicit CemMd(CemConfig config = {});
  std::string name() const override { return "cem-md"; }
  OptimizerResult optimize(BatchObjective& f, std::uint64_t seed) const override;
  /// A CemRun (pausable).
  std::unique_ptr<OptimizerRun> start(BatchObjective& f, std::uint64_t seed) const override;
  const CemConfig& config() const { return config_; }

 private:
  CemConfig config_;
};

/// One CEM-MD run (Alg. 1) that can pause and resume: run() iterates until the run converges (the
/// early stop of CemConfig) or reaches max_iterations, or until `enough` accepts a new best sample;
/// calling run() again continues. Without a convergence phase (CemConfig::converge_population 0,
/// converge_keep_elites false) pausing does not change the run: resumed to the end, it gives exactly
/// CemMd::optimize's result (same samples, same random stream); with one, the generations after the
/// first pause use it. The planner uses the pause to report a skeleton as solved as soon as a good
/// enough subgoal is found, and resumes it later.
class CemRun final : public OptimizerRun {
 public:
  /// f must outlive the run. mu0 / sigma0 (both or neither): start from this Gaussian instead of
  /// the uniform generation 0 (categorical variables still start uniform).
  CemRun(BatchObjective& f, const CemConfig& config, std::mt19937_64 rng, const Eigen::VectorXd* mu0 = nullptr,
         const Eigen::VectorXd* sigma0 = nullptr);
  const OptimizerResult& run(const Enough& enough = {}) override;
  bool finished() const override { return finished_; }
  const OptimizerResult& result() const override { return res_; }

 private:
  // Population n and its elite count; keeps the distribution.
  void set_population(int n);
  // The convergence phase, once, when run() is called after a pause.
  void enter_convergence_phase();

  BatchObjective* f_;
  CemConfig cfg_;
  std::mt19937_64 rng_;
  int nv_ = 0, n_ = 0, ne_ = 0;
  OptimizerResult res_;
  tt::PointBatch z_;
  Eigen::VectorXd J_;
  std::vector<int> order_;
  Eigen::VectorXd mu_, sigma_;
  std::vector<std::vector<double>> prob_;
  bool gaussian_ = false, finished_ = false;
  bool paused_ = false, converging_ = false;
  // Rows [0, kept_) of z_ / J_ hold the previous generation's elites (convergence phase).
  int kept_ = 0;
  int flat_ = 0;
};

struct ShootingConfig {
  /// Uniform samples in total; >= 1.
  int samples = 10000;
  /// Samples per objective call; >= 1.
  int batch = 1000;
};

/// Random shooting: uniform samples over the box and the categories; the best is returned.
class RandomShooting final : public Optimizer {
 public:
  explicit RandomShooting(ShootingConfig config = {});
  std::string name() const override { return "shooting"; }
  OptimizerResult optimize(BatchObjective& f, std::uint64_t seed) const override;

 private:
  ShootingConfig config_;
};

struct TtgoConfig {
  /// Nodes per continuous variable (uniform on [lo, hi]); >= 2.
  int nodes = 20;
  /// TT-cross: maximum rank and target relative error.
  int rmax = 20;
  double eps = 1e-3;
  int max_sweeps = 10;
  /// Candidates from the deterministic top-k beam and from prioritised sampling; >= 1 and >= 0.
  int top_k = 10;
  int samples = 100;
  /// Sampling priority alpha in [0, 1).
  double alpha = 0.9;
  /// Local refinement: CEM generations around the best candidate, population, initial std as a
  /// fraction of the node spacing; generations >= 0.
  int refine_iterations = 20;
  int refine_population = 200;
  double refine_std_nodes = 1.0;
};

/// TTGO (Shetty et al.): TT-cross of J over the product grid (continuous nodes, categorical values),
/// shifted positive; candidates from the top-k beam and prioritised sampling, evaluated exactly; then
/// a short local CEM around the best (categorical variables kept). approximation_seconds is the cross.
class Ttgo final : public Optimizer {
 public:
  explicit Ttgo(TtgoConfig config = {});
  std::string name() const override { return "ttgo"; }
  OptimizerResult optimize(BatchObjective& f, std::uint64_t seed) const override;

 private:
  TtgoConfig config_;
};

/// A registered optimiser (optimizer_names()) with optional overrides of its config fields (JSON
/// object). Throws std::invalid_argument naming the optimiser or field, the bad value and the allowed
/// range, or an unknown name and the registered ones.
std::unique_ptr<Optimizer> make_optimizer(const std::string& name, const nlohmann::json& overrides = nlohmann::json::object());
/// The registered optimiser names, in registration order: cem-md, shooting, ttgo. What requests,
/// benchmarks and tests validate against.
const std::vector<std::string>& optimizer_names();

}  // namespace lsp::planner
