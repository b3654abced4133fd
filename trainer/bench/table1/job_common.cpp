#include "trainer/bench/table1/job_common.hpp"

#include "lsp_bench_build.hpp"  // generated: LSP_BENCH_BUILD

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "common/report/bench_report.hpp"

namespace lsp::trainer::table1 {

TrainingProfile ttpi_profile(const nlohmann::json& spec) {
  return make_profile(spec.at("ttpi_profile").get<std::string>(), spec.at("skill").get<std::string>());
}

EvalConfig eval_config(const nlohmann::json& spec) {
  EvalConfig e = ttpi_profile(spec).eval;
  e.starts = spec.at("starts").get<int>();
  e.pairs = spec.at("pairs").get<int>();
  e.seed = spec.at("eval_seed").get<std::uint64_t>();
  validate(e);
  return e;
}

EvalConfig curve_config(const nlohmann::json& spec) {
  EvalConfig e = eval_config(spec);
  e.starts = spec.at("curve_starts").get<int>();
  e.pairs = spec.at("curve_pairs").get<int>();
  // Not the evaluation's states: the curve must not be tuned on the table's starts and pairs.
  e.seed = spec.at("eval_seed").get<std::uint64_t>() + 1000003;
  return e;
}

void use_threads(const nlohmann::json& spec) { omp_set_num_threads(spec.at("threads").get<int>()); }

double wall_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double clock_now(const nlohmann::json& spec) { return spec.at("clock").get<std::string>() == "cpu" ? process_cpu_seconds() : wall_seconds(); }

std::string cell(double v) {
  if (!std::isfinite(v)) return "NA";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double number(const std::string& s) { return s == "NA" || s.empty() ? std::nan("") : std::stod(s); }

void write_curve(const std::filesystem::path& dir, const std::vector<CurvePoint>& points) {
  report::Table t;
  t.columns = {"clock_seconds", "transitions", "success", "value_prediction", "validation_success"};
  for (const CurvePoint& p : points)
    t.add_row({cell(p.clock_seconds), cell(p.transitions), cell(p.success), cell(p.value_prediction), cell(p.validation_success)});
  report::write_csv(t, dir / "curve.csv");
}

std::vector<CurvePoint> read_curve(const std::filesystem::path& dir) {
  std::vector<CurvePoint> out;
  if (!std::filesystem::exists(dir / "curve.csv")) return out;
  const report::Table t = report::read_csv(dir / "curve.csv");
  for (const auto& r : t.rows) out.push_back({number(r[0]), number(r[1]), number(r[2]), number(r[3]), number(r[4])});
  return out;
}

void write_pair_values(const std::filesystem::path& dir, const Eigen::VectorXd& v) {
  const std::filesystem::path tmp = dir / "pair_values.csv.tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f.precision(17);
    for (Eigen::Index i = 0; i < v.size(); ++i) f << v(i) << "\n";
    if (!f) throw std::runtime_error("cannot write '" + tmp.string() + "'");
  }
  std::filesystem::rename(tmp, dir / "pair_values.csv");
}

Eigen::VectorXd read_pair_values(const std::filesystem::path& dir) {
  std::ifstream f(dir / "pair_values.csv");
  std::vector<double> v;
  for (double x; f >> x;) v.push_back(x);
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

batch::Row base_row(const nlohmann::json& spec, const EvalConfig& eval, const EvalResult& r) {
  return {{"budget", spec.at("budget").get<std::string>()},
          {"skill", spec.at("skill").get<std::string>()},
          {"method", spec.at("method").get<std::string>()},
          {"seed", std::to_string(spec.at("seed").get<int>())},
          {"clock", spec.at("clock").get<std::string>()},
          {"success_rate", cell(r.success_rate)},
          {"value_prediction", cell(r.value_prediction)},
          {"mean_return", cell(r.mean_return)},
          {"starts", std::to_string(r.starts)},
          {"pairs", std::to_string(r.pairs)},
          {"horizon", std::to_string(eval.rollout.steps)},
          {"eval_seed", std::to_string(eval.seed)},
          {"eval_seconds", cell(r.seconds)},
          {"build", LSP_BENCH_BUILD}};
}

}  // namespace lsp::trainer::table1
