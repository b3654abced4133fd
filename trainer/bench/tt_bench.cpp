// `lsp-bench tt`: TT-cross of analytic functions on [-1, 1]^d with n uniform nodes per axis; one table
// row per case with time, evaluations, rank and the error on random grid points.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/tt/cross.hpp"
#include "trainer/bench/commands.hpp"

namespace lsp::trainer {
namespace {

using tt::IndexBatch;

/// f(x, d) for one point x in [-1, 1]^d.
using ScalarFunction = double (*)(const double* x, int d);

struct TestFunction {
  const char* name;
  const char* formula;
  ScalarFunction f;
};

double inverse_quadratic(const double* x, int d) {
  double s = 0;
  for (int k = 0; k < d; ++k) s += x[k] * x[k];
  return 1.0 / (1.0 + s);
}

double exp_norm(const double* x, int d) {
  double s = 0;
  for (int k = 0; k < d; ++k) s += x[k] * x[k];
  return std::exp(-std::sqrt(s));
}

double ackley(const double* x, int d) {
  constexpr double kTwoPi = 6.283185307179586;
  double s = 0, c = 0;
  for (int k = 0; k < d; ++k) {
    s += x[k] * x[k];
    c += std::cos(kTwoPi * x[k]);
  }
  return -20.0 * std::exp(-0.2 * std::sqrt(s / d)) - std::exp(c / d) + 20.0 + std::exp(1.0);
}

double sin_sum(const double* x, int d) {
  double s = 0;
  for (int k = 0; k < d; ++k) s += x[k];
  return std::sin(s);
}

const std::vector<TestFunction>& test_functions() {
  static const std::vector<TestFunction> all = {
      {"inverse_quadratic", "1/(1+sum x^2)", inverse_quadratic},
      {"exp_norm", "exp(-||x||_2)", exp_norm},
      {"ackley", "Ackley: -20 exp(-0.2 sqrt(sum x^2/d)) - exp(sum cos(2 pi x)/d) + 20 + e", ackley},
      {"sin_sum", "sin(sum x)", sin_sum},
  };
  return all;
}

struct TtBenchConfig {
  std::vector<std::string> functions;
  std::vector<int> dims = {6, 10};
  std::vector<int> nodes = {20, 50};
  double tol = 1e-6;
  std::string format = "text";
  int threads = 1;
  std::uint64_t seed = 0;
  int error_points = 10000;
  tt::CrossOptions cross;
};

struct Row {
  std::string function;
  int d = 0, n = 0;
  double tol = 0, seconds = 0;
  long evals = 0;
  int max_rank = 0;
  double max_abs_err = 0, max_rel_err = 0;
};

// The black box on the grid: index -> node value -> f. Pure, so safe to call from several threads.
tt::BatchFunction on_grid(ScalarFunction f, int d, int n) {
  std::vector<double> nodes(n);
  for (int i = 0; i < n; ++i) nodes[i] = -1.0 + 2.0 * i / (n - 1);
  return [f, d, nodes](const IndexBatch& idx, Eigen::Ref<Eigen::VectorXd> values) {
    std::vector<double> x(d);
    for (Eigen::Index p = 0; p < idx.rows(); ++p) {
      for (int k = 0; k < d; ++k) x[k] = nodes[idx(p, k)];
      values(p) = f(x.data(), d);
    }
  };
}

Row run_case(const TestFunction& fn, int d, int n, const TtBenchConfig& cfg) {
  const tt::BatchFunction f = on_grid(fn.f, d, n);
  tt::CrossOptions options = cfg.cross;
  options.eps = cfg.tol;
  options.seed = cfg.seed;
  options.parallel_black_box = true;
  const std::vector<int> sizes(d, n);
  options.on_sweep = [&](const tt::CrossStats& s) {
    int r = 0;
    for (int v : s.ranks) r = std::max(r, v);
    spdlog::debug("  sweep {}: max rank {}, est. error {:.2e}, {} evaluations", s.sweeps, r, s.error_estimate, s.evaluations);
  };
  const tt::CrossResult res = tt::cross(sizes, f, options);

  // Errors on random grid points drawn independently of the cross (own seed stream).
  std::mt19937_64 rng(cfg.seed ^ 0x5bd1e995u);
  std::uniform_int_distribution<int> pick(0, n - 1);
  IndexBatch idx(cfg.error_points, d);
  for (Eigen::Index p = 0; p < idx.rows(); ++p)
    for (int k = 0; k < d; ++k) idx(p, k) = pick(rng);
  Eigen::VectorXd exact(idx.rows());
  f(idx, exact);
  const Eigen::VectorXd approx = res.tt.eval(idx);
  Row row{fn.name, d, n, cfg.tol, res.stats.seconds, res.stats.evaluations, res.tt.max_rank(), 0.0, 0.0};
  row.max_abs_err = (approx - exact).cwiseAbs().maxCoeff();
  const double fmax = exact.cwiseAbs().maxCoeff();
  row.max_rel_err = fmax > 0 ? row.max_abs_err / fmax : row.max_abs_err;
  spdlog::info("{} d={} n={}: {:.3f} s, {} evaluations, {} sweeps, max rank {}, max rel err {:.2e}{}", fn.name, d, n, row.seconds, row.evals,
               res.stats.sweeps, row.max_rank, row.max_rel_err, res.stats.converged ? "" : " (NOT converged)");
  return row;
}

void print(const std::vector<Row>& rows, const std::string& format) {
  if (format == "csv") {
    std::printf("function,d,n,tol,seconds,evals,max_rank,max_abs_err,max_rel_err\n");
    for (const Row& r : rows)
      std::printf("%s,%d,%d,%.3g,%.4f,%ld,%d,%.3e,%.3e\n", r.function.c_str(), r.d, r.n, r.tol, r.seconds, r.evals, r.max_rank, r.max_abs_err, r.max_rel_err);
    return;
  }
  std::printf("%-18s %3s %4s %8s %9s %9s %8s %11s %11s\n", "function", "d", "n", "tol", "seconds", "evals", "max_rank", "max_abs_err", "max_rel_err");
  for (const Row& r : rows)
    std::printf("%-18s %3d %4d %8.1e %9.4f %9ld %8d %11.2e %11.2e\n", r.function.c_str(), r.d, r.n, r.tol, r.seconds, r.evals, r.max_rank, r.max_abs_err,
                r.max_rel_err);
}

void run(const TtBenchConfig& cfg) {
  omp_set_num_threads(cfg.threads);
  std::vector<Row> rows;
  for (const TestFunction& fn : test_functions()) {
    if (!cfg.functions.empty() && std::find(cfg.functions.begin(), cfg.functions.end(), fn.name) == cfg.functions.end()) continue;
    for (int d : cfg.dims)
      for (int n : cfg.nodes) rows.push_back(run_case(fn, d, n, cfg));
  }
  print(rows, cfg.format);
  std::fflush(stdout);
}

}  // namespace

void add_tt_bench(CLI::App& app) {
  auto cfg = std::make_shared<TtBenchConfig>();
  CLI::App* sub = app.add_subcommand("tt", "TT-cross of analytic functions on [-1,1]^d (uniform nodes): seconds, evaluations, rank, errors on random grid points");
  std::vector<std::string> names;
  std::string list;
  for (const TestFunction& fn : test_functions()) {
    names.push_back(fn.name);
    list += std::string("\n    ") + fn.name + ": " + fn.formula;
  }
  sub->add_option("--functions", cfg->functions, "functions to run (default: all):" + list)->check(CLI::IsMember(names));
  sub->add_option("--dims", cfg->dims, "dimensions d to run, each >= 1 (default: 6 10)")->check(CLI::Range(1, 1000));
  sub->add_option("--nodes", cfg->nodes, "nodes n per axis to run, each >= 2 (default: 20 50)")->check(CLI::Range(2, 1000000));
  sub->add_option("--tol", cfg->tol, "cross tolerance eps: relative max error on held-out points, > 0 (default: 1e-6)")->check(CLI::PositiveNumber);
  sub->add_option("--format", cfg->format, "table format: text or csv (default: text)")->check(CLI::IsMember({"text", "csv"}));
  sub->add_option("--threads", cfg->threads, "OpenMP threads for the black-box batches, >= 1 (default: 1; on a busy machine also set OMP_WAIT_POLICY=passive)")->check(CLI::Range(1, 1024));
  sub->add_option("--seed", cfg->seed, "seed of the cross and of the error points (default: 0)");
  sub->add_option("--error-points", cfg->error_points, "random grid points for max_abs_err / max_rel_err, >= 1 (default: 10000)")->check(CLI::Range(1, 100000000));
  sub->add_option("--rmax", cfg->cross.rmax, "largest TT rank, >= 1 (default: 100)")->check(CLI::Range(1, 100000));
  sub->add_option("--kick-rank", cfg->cross.kick_rank, "extra pivots per bond beyond the revealed rank, >= 1 (default: 2)")->check(CLI::Range(1, 1000));
  sub->add_option("--kick-growth", cfg->cross.kick_growth, "extras on a bond that needs all its pivots: max(kick-rank, kick-growth * rank), in [0,4] (default: 0.25)")
      ->check(CLI::Range(0.0, 4.0));
  sub->add_option("--pivot-tol", cfg->cross.pivot_tol, "prrLU stop at residual < pivot_tol * tol * max|f|, in (0,1] (default: 0.1)")->check(CLI::Range(1e-12, 1.0));
  sub->add_option("--test-points", cfg->cross.test_points, "random points of the cross: initial-rank seed the pivots, the rest are held out for the stopping rule, > initial-rank (default: 1000)")->check(CLI::Range(2, 100000000));
  sub->add_option("--initial-rank", cfg->cross.initial_rank, "starting right pivots per bond, >= 1 (default: 1)")->check(CLI::Range(1, 100000));
  sub->add_option("--max-sweeps", cfg->cross.max_sweeps, "sweep limit of the cross, >= 1 (default: 30)")->check(CLI::Range(1, 100000));
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::trainer
