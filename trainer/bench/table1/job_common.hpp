#pragma once
// What every Table I job shares: its evaluation and curve settings from the spec, the budget clock,
// the learning-curve points it writes (curve.csv) and V at the evaluation pairs (pair_values.csv),
// from which the report scores value prediction against the reference returns.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/policy/rollout.hpp"
#include "common/skills/skill.hpp"
#include "trainer/bench/batch/results_file.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/profiles.hpp"

namespace lsp::trainer::table1 {

/// The evaluation of a job: the TTPI profile's horizon with the spec's starts, pairs and seed.
EvalConfig eval_config(const nlohmann::json& spec);
/// The curve points' evaluation: the same horizon, spec curve_starts / curve_pairs, its own seed.
EvalConfig curve_config(const nlohmann::json& spec);
/// The TTPI profile of the spec's skill (make_profile(spec.ttpi_profile, spec.skill)).
TrainingProfile ttpi_profile(const nlohmann::json& spec);
/// Sets OpenMP's thread count to spec.threads.
void use_threads(const nlohmann::json& spec);

/// The budget clock of spec.clock ("wall" or "cpu"), s since an arbitrary origin.
double clock_now(const nlohmann::json& spec);
/// The steady wall clock, s since an arbitrary origin.
double wall_seconds();

/// One learning-curve point.
struct CurvePoint {
  double clock_seconds = 0.0;
  double transitions = 0.0;
  double success = 0.0;
  double value_prediction = 0.0;
  /// The method's own validation success at this point (NaN when it has none).
  double validation_success = 0.0;
};
void write_curve(const std::filesystem::path& job_dir, const std::vector<CurvePoint>& points);
std::vector<CurvePoint> read_curve(const std::filesystem::path& job_dir);

/// V at the evaluation pairs, one per line (2 x pairs lines).
void write_pair_values(const std::filesystem::path& job_dir, const Eigen::VectorXd& values);
/// Empty when the file is missing.
Eigen::VectorXd read_pair_values(const std::filesystem::path& job_dir);

/// The row cells every job fills from its spec and evaluation.
batch::Row base_row(const nlohmann::json& spec, const EvalConfig& eval, const EvalResult& result);

/// "%.6g" of a number, "NA" for NaN.
std::string cell(double v);
/// A cell back as a number (NaN for "NA" or empty).
double number(const std::string& cell);

/// Registration of the job kinds (each in its own file; SAC / PPO only when libtorch is built).
void register_ttpi_executor();
void register_rl_executor();
bool rl_built();

}  // namespace lsp::trainer::table1
