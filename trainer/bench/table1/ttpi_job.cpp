// The TTPI job of the Table I batch: a stored model when its profile and seed match, else TTPI
// trained here with the profile and seed (saved in the job folder); a curve point after every
// policy iteration; the evaluation every method gets.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include <spdlog/spdlog.h>

#include "common/policy/skill_model.hpp"
#include "common/store/model_store.hpp"
#include "trainer/bench/table1/batch_jobs.hpp"
#include "trainer/bench/table1/job_common.hpp"
#include "trainer/ttpi/skill_store.hpp"
#include "trainer/ttpi/ttpi.hpp"

namespace lsp::trainer::table1 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The stored model of the skill when it was trained with this profile and seed.
bool stored_matches(const nlohmann::json& spec) {
  const std::string store = spec.value("store", "");
  if (store.empty()) return false;
  const auto file = store::model_path(store, spec.at("skill").get<std::string>());
  if (!std::filesystem::exists(file)) return false;
  const store::Model m = store::load_model(file);
  return m.metadata.value("profile", "") == spec.at("ttpi_profile").get<std::string>() &&
         m.metadata.value("seed", std::uint64_t{0}) == spec.at("seed").get<std::uint64_t>() && !m.metadata.contains("shared_from");
}

batch::Row finish(const nlohmann::json& spec, const std::filesystem::path& dir, const policy::SkillModel& m, double wall0) {
  const EvalConfig eval = eval_config(spec);
  const EvalResult r = evaluate(*m.skill, m.policy_function(), [&](const tt::PointBatch& x) { return m.value_at(x); }, eval);
  write_pair_values(dir, m.value_at(evaluation_pairs(m.skill->state_grid(), eval)));
  batch::Row row = base_row(spec, eval, r);
  row["profile"] = spec.at("ttpi_profile").get<std::string>();
  row["wall_seconds"] = cell(wall_seconds() - wall0);
  return row;
}

batch::Row run_ttpi(const nlohmann::json& spec, const std::filesystem::path& dir, const std::filesystem::path& results_dir) {
  use_threads(spec);
  const double wall0 = wall_seconds();
  const std::string name = spec.at("skill").get<std::string>();
  if (stored_matches(spec)) {
    const std::filesystem::path store = spec.at("store").get<std::string>();
    const policy::SkillModel m = policy::load_skill_model(store, name);
    const nlohmann::json metrics = m.metadata.value("metrics", nlohmann::json::object());
    // The stored history has each iteration's time and validation success (no value prediction).
    std::vector<CurvePoint> curve;
    double t = 0.0;
    for (const auto& h : m.metadata.value("history", nlohmann::json::array())) {
      t += h.value("seconds", 0.0);
      const double vs = h["validation_success"].is_number() ? h["validation_success"].get<double>() : kNaN;
      curve.push_back({t, kNaN, vs, kNaN, vs});
    }
    write_curve(dir, curve);
    batch::Row row = finish(spec, dir, m, wall0);
    row["source"] = "store " + store.string() + " (wall-clock training time)";
    row["train_seconds"] = cell(metrics.value("train_seconds", kNaN));
    row["model"] = store::model_path(store, name).string();
    return row;
  }

  TrainingProfile prof = ttpi_profile(spec);
  prof.ttpi.seed = spec.at("seed").get<std::uint64_t>();
  const auto skill = skills::make_skill(name, prof.skill_overrides);
  const EvalConfig curve_eval = curve_config(spec);
  std::vector<CurvePoint> curve;
  double aside = 0.0;  // clock spent on curve points, not training
  double transitions = 0.0;
  const double c0 = clock_now(spec);
  const TtpiResult res = train_ttpi(*skill, prof.ttpi, [&](const IterationStats& st, const TtpiResult& now) {
    const double t0 = clock_now(spec);
    transitions += static_cast<double>(st.value.evaluations + st.advantage.evaluations);
    const EvalResult e = evaluate(*skill, now.policy_function(*skill), now.value, curve_eval);
    curve.push_back({t0 - c0 - aside, transitions, e.success_rate, e.value_prediction, st.validation_success});
    aside += clock_now(spec) - t0;
    return true;
  });
  const double train_seconds = clock_now(spec) - c0 - aside;
  write_curve(dir, curve);
  store::save_model(store::model_path(dir, name), make_store_model(*skill, prof, res, std::nullopt, train_seconds));
  const policy::SkillModel m = policy::load_skill_model(dir, name);
  batch::Row row = finish(spec, dir, m, wall0);
  row["source"] = "trained in the batch";
  row["train_seconds"] = cell(train_seconds);
  row["transitions"] = cell(transitions);
  row["model"] = std::filesystem::relative(store::model_path(dir, name), results_dir).string();
  spdlog::info("{} ttpi seed {}: {:.1f} s of training ({} clock), success {}, value prediction {}", name, prof.ttpi.seed, train_seconds,
               spec.at("clock").get<std::string>(), row["success_rate"], row["value_prediction"]);
  return row;
}

}  // namespace

void register_ttpi_executor() { batch::register_executor("table1-ttpi", run_ttpi); }

}  // namespace lsp::trainer::table1
