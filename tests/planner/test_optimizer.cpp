// CEM-MD, random shooting and TTGO on mixed-integer test functions with known optima.

#include <catch2/catch.hpp>

#include <cmath>

#include "common/base/angles.hpp"
#include "planner/core/optimizer.hpp"

using namespace lsp::planner;
using lsp::kPi;

namespace {


// f(x, c1, c2) = -||x - x*||^2 - 0.5 (c1 - pi/2)^2 - |c2 - 1|, x in [-2, 2]^3, c1 in the four flush
// yaws, c2 in {0, 1, 2}: the unique maximum f* = 0 is at x* = (0.3, -1.2, 1.7), c1 = pi/2, c2 = 1.
FunctionObjective mixed_quadratic() {
  std::vector<Variable> v;
  for (int i = 0; i < 3; ++i) v.push_back({"x" + std::to_string(i), false, -2.0, 2.0, {}});
  v.push_back({"c1", true, 0, 0, {-kPi, -kPi / 2, 0.0, kPi / 2}});
  v.push_back({"c2", true, 0, 0, {0.0, 1.0, 2.0}});
  return FunctionObjective(v, [](const lsp::tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) {
    const double xs[3] = {0.3, -1.2, 1.7};
    for (Eigen::Index p = 0; p < z.rows(); ++p) {
      double f = 0.0;
      for (int i = 0; i < 3; ++i) f -= (z(p, i) - xs[i]) * (z(p, i) - xs[i]);
      f -= 0.5 * (z(p, 3) - kPi / 2) * (z(p, 3) - kPi / 2) + std::abs(z(p, 4) - 1.0);
      J(p) = f;
    }
  });
}

double distance_to_optimum(const Eigen::VectorXd& z) {
  return std::sqrt(std::pow(z(0) - 0.3, 2) + std::pow(z(1) + 1.2, 2) + std::pow(z(2) - 1.7, 2));
}

// A categorical trap: the continuous optimum of the wrong category is broad, that of the right one
// narrow and higher. f = max over the chosen c: c = 0 -> -0.2 - 0.1 x^2, c = 1 -> -20 (x - 1.5)^2.
FunctionObjective narrow_peak() {
  std::vector<Variable> v{{"x", false, -2.0, 2.0, {}}, {"c", true, 0, 0, {0.0, 1.0}}};
  return FunctionObjective(v, [](const lsp::tt::PointBatch& z, Eigen::Ref<Eigen::VectorXd> J) {
    for (Eigen::Index p = 0; p < z.rows(); ++p)
      J(p) = z(p, 1) < 0.5 ? -0.2 - 0.1 * z(p, 0) * z(p, 0) : -20.0 * (z(p, 0) - 1.5) * (z(p, 0) - 1.5);
  });
}

}  // namespace

TEST_CASE("CEM-MD run to its iteration cap contracts onto the mixed-integer optimum", "[optimizer]") {
  auto f = mixed_quadratic();
  CemConfig c;
  c.tolerance = 0.0;  // no early stop: run all H generations
  c.max_iterations = 100;
  const OptimizerResult r = CemMd(c).optimize(f, 1);
  // The elite Gaussian contracts geometrically to its floor sigma_min = 1e-4 x range = 4e-4 per
  // coordinate; the best of C = 1000 samples of N(x*, sigma_min^2 I_3) lies within a few sigma_min
  // sqrt(3) ~ 2e-3 of x*. 1e-2 leaves a factor 5.
  CHECK(distance_to_optimum(r.z) < 1e-2);
  CHECK(r.z(3) == Approx(kPi / 2));
  CHECK(r.z(4) == 1.0);
  CHECK(r.iterations == 100);
  CHECK(r.evaluations == 100 * 1000);
}

TEST_CASE("CEM-MD with the paper's settings and early stop", "[optimizer]") {
  auto f = mixed_quadratic();
  const OptimizerResult r = CemMd().optimize(f, 2);
  // The stop fires after `patience` generations whose best improved by < 1e-3 each. Near x* the best of 1000
  // Gaussian samples improves by about sigma^2 per generation, so at the stop sigma^2 < 1e-3 and the
  // best lies within ~sqrt(3 x 1e-3) = 0.055 of x*, f >= -3e-3; we check f >= -1e-2 and d < 0.1.
  CHECK(r.objective >= -1e-2);
  CHECK(distance_to_optimum(r.z) < 0.1);
  CHECK(r.z(3) == Approx(kPi / 2));
  CHECK(r.z(4) == 1.0);
  CHECK(r.iterations < 300);
}

TEST_CASE("CEM-MD picks the category with the narrow higher peak", "[optimizer]") {
  auto f = narrow_peak();
  const OptimizerResult r = CemMd().optimize(f, 3);
  // The c = 1 peak (value 0) beats the c = 0 plateau (<= -0.2); CEM must not lock onto c = 0.
  CHECK(r.z(1) == 1.0);
  // Within the peak, f = -20 d^2 >= -1e-2 means d <= 0.022 (same early-stop argument as above).
  CHECK(r.objective >= -1e-2);
}

TEST_CASE("optimisers are deterministic for a seed", "[optimizer]") {
  auto f = mixed_quadratic();
  REQUIRE(optimizer_names() == std::vector<std::string>{"cem-md", "shooting", "ttgo"});
  for (const std::string& name : optimizer_names()) {
    const auto opt = make_optimizer(name);
    const OptimizerResult a = opt->optimize(f, 42), b = opt->optimize(f, 42);
    INFO(name);
    CHECK(a.z == b.z);
    CHECK(a.objective == b.objective);
  }
}

TEST_CASE("random shooting and TTGO reach the mixed-integer optimum to their resolution", "[optimizer]") {
  auto f = mixed_quadratic();
  // Shooting: 10^4 uniform samples, 12 categorical combinations, so ~833 land on the right one in a
  // 64 m^3 box; the nearest is at ~ (64 / (833 x 4.19))^(1/3) = 0.27 from x*: f >= -0.3 holds with margin.
  const OptimizerResult s = RandomShooting().optimize(f, 5);
  CHECK(s.objective >= -0.3);
  // TTGO: the TT of this rank-2-separable f is exact up to the cross tolerance, the beam finds the best
  // node (spacing 4/19 = 0.21, so within 0.105 per coordinate), the refinement CEM then converges
  // (same early-stop argument as CEM-MD): f >= -1e-2.
  const OptimizerResult t = Ttgo().optimize(f, 5);
  CHECK(t.objective >= -1e-2);
  CHECK(t.z(3) == Approx(kPi / 2));
  CHECK(t.z(4) == 1.0);
  CHECK(t.approximation_seconds > 0.0);
  CHECK(t.approximation_seconds + t.inference_seconds <= t.seconds * 1.01 + 1e-6);
}

TEST_CASE("optimiser options are validated with the field named", "[optimizer]") {
  REQUIRE_THROWS_WITH(make_optimizer("annealing"), Catch::Contains("unknown 'annealing'") && Catch::Contains("cem-md, shooting, ttgo"));
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"population", 1}}), Catch::Contains("cem-md.population"));
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"elite_fraction", 1.5}}), Catch::Contains("cem-md.elite_fraction"));
  REQUIRE_THROWS_WITH(make_optimizer("ttgo", {{"alpha", 1.0}}), Catch::Contains("ttgo.alpha: 1 is outside [0, 1)"));
  // One field list per config: the parser and the constructor refuse the same values in the same words.
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"population", 1}}), "cem-md.population: 1 is outside [2, 10000000]");
  CemConfig c;
  c.population = 1;
  REQUIRE_THROWS_WITH(CemMd(c), "cem-md.population: 1 is outside [2, 10000000]");
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"population", 10.5}}), Catch::Contains("cem-md.population: 10.5 is not a whole number"));
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"converge_keep_elites", 1}}), Catch::Contains("expected true or false"));
  REQUIRE_THROWS_WITH(make_optimizer("cem-md", {{"converge_population", 2000}}), Catch::Contains("cem-md.converge_population: 2000 is outside [0, 1000]"));
  REQUIRE_THROWS_WITH(make_optimizer("shooting", {{"population", 10}}), Catch::Contains("unknown 'population'") && Catch::Contains("samples, batch"));
  REQUIRE_NOTHROW(make_optimizer("cem-md", {{"population", 50}, {"converge_population", 20}, {"converge_keep_elites", true}}));
}

TEST_CASE("Without a convergence phase a CEM run paused and resumed gives exactly the uninterrupted run", "[optimizer]") {
  auto f = mixed_quadratic();
  CemConfig paper;  // Alg. 1 as written: one population size throughout
  paper.converge_population = 0;
  paper.converge_keep_elites = false;
  const OptimizerResult whole = CemMd(paper).optimize(f, 11);
  CemRun run(f, paper, std::mt19937_64(11));
  int pauses = 0;
  // Pause at every improvement for a while: each pause must leave the sampling state untouched.
  while (!run.finished()) {
    run.run([&](const Eigen::VectorXd&) { return ++pauses <= 5; });
  }
  CHECK(pauses > 5);  // the run improved after its last pause, so it really resumed
  const OptimizerResult& r = run.result();
  CHECK(r.iterations == whole.iterations);
  CHECK(r.evaluations == whole.evaluations);
  CHECK(r.objective == whole.objective);  // bit-identical: the same samples in the same order
  CHECK(r.z == whole.z);
}

TEST_CASE("The convergence phase refines a paused run with fewer samples and never loses its best", "[optimizer]") {
  auto f = mixed_quadratic();
  const CemConfig c;  // defaults: a smaller, elite-keeping population after the first pause
  REQUIRE(c.converge_population > 0);
  REQUIRE(c.converge_population < c.population);
  CemRun run(f, c, std::mt19937_64(11));
  run.run([](const Eigen::VectorXd&) { return true; });  // pause at the first improvement
  REQUIRE_FALSE(run.finished());
  const double at_pause = run.result().objective;
  const long evaluations_at_pause = run.result().evaluations;
  const int generations_at_pause = run.result().iterations;
  run.run();
  const OptimizerResult& r = run.result();
  CHECK(r.objective >= at_pause);
  // Every generation after the pause evaluates at most converge_population new samples.
  CHECK(r.evaluations - evaluations_at_pause <= static_cast<long>(r.iterations - generations_at_pause) * c.converge_population);
  CemConfig paper = c;
  paper.converge_population = 0;
  paper.converge_keep_elites = false;
  const OptimizerResult whole = CemMd(paper).optimize(f, 11);
  CHECK(r.evaluations < whole.evaluations);
}
