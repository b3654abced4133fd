#include "trainer/ttpi/skill_store.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "common/policy/skill_model.hpp"
#include "common/store/value_units.hpp"

#ifndef LSP_VERSION
#define LSP_VERSION "0.0.0"
#endif

namespace lsp::trainer {
namespace {

nlohmann::json spaces(const tt::Grid& g) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& a : g.axes()) {
    nlohmann::json e = {{"name", a.name()}, {"kind", a.is_categorical() ? "categorical" : "continuous"}};
    if (a.is_categorical()) {
      e["values"] = a.nodes();
    } else {
      e["lo"] = a.lo();
      e["hi"] = a.hi();
      e["nodes"] = a.size();
    }
    arr.push_back(std::move(e));
  }
  return arr;
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json final_evaluation_json(int backups, int steps, double error_bound, double bellman_residual, double seconds) {
  return {{"backups", backups},
          {"steps", steps},
          {"value_error_bound", finite_or_null(error_bound)},
          {"bellman_residual", finite_or_null(bellman_residual)},
          {"seconds", seconds}};
}

// The stored metrics of an evaluation, into the model's "metrics" object.
void write_metrics(const EvalResult& e, nlohmann::json& metrics) {
  metrics["success_rate"] = e.success_rate;
  metrics["value_prediction"] = e.value_prediction;
  metrics["starts"] = e.starts;
  metrics["pairs"] = e.pairs;
  metrics["mean_return"] = e.mean_return;
  if (e.starts > 0) write_final_errors(e, metrics);
}

nlohmann::json without_name(nlohmann::json p) {
  p.erase("skill");
  return p;
}

}  // namespace

TrainingProfile resolve_profile(const std::string& skill, const TrainRequest& r) {
  TrainingProfile p;
  try {
    p = make_profile(r.profile, skill);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    if (msg.rfind("unknown profile", 0) == 0) throw std::invalid_argument("--profile: " + msg);
    throw std::invalid_argument("SKILL: " + msg);
  }
  if (r.iterations) {
    p.ttpi.iterations = *r.iterations;
    check_field(ttpi_fields(), "iterations", p.ttpi, "--iterations");
  }
  if (r.backups) {
    p.ttpi.value_backups = *r.backups;
    check_field(ttpi_fields(), "value_backups", p.ttpi, "--backups");
  }
  if (r.evaluation_steps) {
    p.ttpi.evaluation_steps = *r.evaluation_steps;
    check_field(ttpi_fields(), "evaluation_steps", p.ttpi, "--evaluation-steps");
  }
  if (r.evaluation_tolerance) {
    p.ttpi.evaluation_tolerance = *r.evaluation_tolerance;
    check_field(ttpi_fields(), "evaluation_tolerance", p.ttpi, "--evaluation-tolerance");
  }
  if (r.patience) {
    p.ttpi.stop_patience = *r.patience;
    check_field(ttpi_fields(), "stop_patience", p.ttpi, "--patience");
  }
  if (r.rest_start) p.ttpi.rest_start = *r.rest_start;
  if (r.value_round) {
    p.ttpi.value_round = *r.value_round;
    check_field(ttpi_fields(), "value_round", p.ttpi, "--value-round");
  }
  if (r.final_backups) {
    p.ttpi.final_evaluation_backups = *r.final_backups;
    check_field(ttpi_fields(), "final_evaluation_backups", p.ttpi, "--final-backups");
  }
  if (r.final_steps) {
    check_range("--final-steps", *r.final_steps, 1, 10000);
    p.ttpi.final_evaluation_steps = *r.final_steps;
  }
  if (r.top_k) {
    check_range("--top-k", *r.top_k, 1, 1e6);
    p.ttpi.policy.top_k = *r.top_k;
  }
  if (r.seed) p.ttpi.seed = *r.seed;
  if (r.eps) {
    check_range("--eps", *r.eps, 0.0, std::numeric_limits<double>::infinity(), true, true);
    p.ttpi.value_cross.eps = *r.eps;
    p.ttpi.advantage_cross.eps = *r.eps;
  }
  if (r.rmax) {
    check_range("--rmax", *r.rmax, 1, std::numeric_limits<int>::max());
    p.ttpi.value_cross.rmax = *r.rmax;
    p.ttpi.advantage_cross.rmax = *r.rmax;
  }
  if (r.nodes) {
    check_range("--nodes", *r.nodes, 2, 100000);
    set_state_nodes(p, *r.nodes);
  }
  return p;
}

store::Model make_store_model(const skills::Skill& skill, const TrainingProfile& profile, const TtpiResult& result,
                              const std::optional<EvalResult>& eval, double train_seconds) {
  store::Model m;
  m.skill = skill.name();
  const tt::Grid& sg = skill.state_grid();
  const IterationStats& f = result.final_evaluation;
  m.tensors["value"] = {sg, result.value};
  m.tensors["policy_value"] = {sg, result.policy_value};
  m.tensors["advantage"] = {sg.concat(skill.action_grid()), result.policy.model()};
  nlohmann::json metrics = {{"train_seconds", train_seconds},
                             {"iterations", result.iterations},
                             {"model_iteration", result.model_iteration},
                             {"stopped_early", result.stopped}};
  if (eval) write_metrics(*eval, metrics);
  if (result.model_iteration < static_cast<int>(result.history.size()) && std::isfinite(result.history[result.model_iteration].validation_success))
    metrics["validation_success_rate"] = result.history[result.model_iteration].validation_success;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : result.history)
    history.push_back({{"iteration", h.iteration},
                       {"seconds", h.seconds},
                       {"value_evaluations", h.value.evaluations},
                       {"advantage_evaluations", h.advantage.evaluations},
                       {"value_max_rank", h.value.ranks.empty() ? 0 : *std::max_element(h.value.ranks.begin(), h.value.ranks.end())},
                       {"advantage_max_rank",
                        h.advantage.ranks.empty() ? 0 : *std::max_element(h.advantage.ranks.begin(), h.advantage.ranks.end())},
                       {"backups", h.backups},
                       {"value_error_bound", finite_or_null(h.value_error_bound)},
                       {"bellman_residual", finite_or_null(h.bellman_residual)},
                       {"validation_success", finite_or_null(h.validation_success)}});
  m.metadata = {{"skill_parameters", skill.parameters()},
                {"state_space", spaces(sg)},
                {"action_space", spaces(skill.action_grid())},
                {"dt", skill.dt()},
                {"gamma", skill.gamma()},
                {"profile", profile.name},
                {"training", to_json(profile.ttpi)},
                {"evaluation", to_json(profile.eval)},
                {"ranks", {{"value", result.value.ranks()}, {"advantage", result.advantage.ranks()}, {"policy_model", result.policy.model().ranks()}}},
                {"metrics", metrics},
                {"final_evaluation", final_evaluation_json(f.backups, profile.ttpi.final_steps(), f.value_error_bound, f.bellman_residual, f.seconds)},
                {"history", history},
                {"seed", profile.ttpi.seed},
                {"policy", {{"top_k", result.policy.config().top_k}, {"refine", result.policy.config().refine}}},
                {"reward_scale", result.reward_scale},
                {store::value_units_key, store::value_units_reward},
                {"version", std::string("lsp-train ") + LSP_VERSION + " (TTPI)"}};
  return m;
}

bool same_dynamics(const skills::Skill& a, const skills::Skill& b) {
  return without_name(a.parameters()) == without_name(b.parameters());
}

store::Model share_model(const store::Model& from, const skills::Skill& to) {
  store::Model m = from;
  m.skill = to.name();
  m.metadata["skill_parameters"] = to.parameters();
  m.metadata["shared_from"] = from.skill;
  return m;
}

std::vector<TrainOutcome> train_skills(const std::vector<std::string>& names, const std::filesystem::path& dir, const TrainRequest& request,
                                       const std::function<bool()>& stop_requested) {
  // Resolve every profile first so that a bad flag fails before any training.
  std::vector<TrainingProfile> profiles;
  // Opening the store for writing: temp files of writers that were killed go first.
  if (std::filesystem::is_directory(dir)) store::remove_stale_temp_files(dir);
  for (const auto& n : names) profiles.push_back(resolve_profile(n, request));

  struct Trained {
    std::unique_ptr<skills::Skill> skill;
    store::Model model;
    TrainOutcome outcome;
  };
  std::vector<Trained> trained;
  std::vector<TrainOutcome> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (stop_requested && stop_requested()) break;
    const TrainingProfile& prof = profiles[i];
    auto skill = skills::make_skill(names[i], prof.skill_overrides);
    TrainOutcome oc;
    oc.skill = names[i];
    oc.file = store::model_path(dir, names[i]);

    const Trained* twin = nullptr;
    for (const auto& t : trained)
      if (same_dynamics(*t.skill, *skill)) twin = &t;
    if (twin != nullptr) {
      store::save_model(oc.file, share_model(twin->model, *skill));
      oc.saved = true;
      oc.iterations = twin->outcome.iterations;
      oc.train_seconds = twin->outcome.train_seconds;
      oc.eval = twin->outcome.eval;
      oc.shared_from = twin->outcome.skill;
      spdlog::info("{}: same dynamics as {}, model shared -> {}", names[i], oc.shared_from, oc.file.string());
      out.push_back(oc);
      continue;
    }

    spdlog::info("{}: training with profile '{}' ({} iterations, state grid {}, seed {})", names[i], prof.name, prof.ttpi.iterations,
                 nlohmann::json(skill->state_grid().sizes()).dump(), prof.ttpi.seed);
    bool stop_seen = false;
    TtpiResult res = train_ttpi(*skill, prof.ttpi, [&](const IterationStats&, const TtpiResult&) {
      stop_seen = stop_requested && stop_requested();
      return !stop_seen;
    });
    oc.iterations = res.iterations;
    oc.train_seconds = res.seconds;
    oc.stopped = res.stopped;
    if (res.iterations == 0) {
      spdlog::warn("{}: stopped before the first iteration completed; {} left untouched", names[i], oc.file.string());
      out.push_back(oc);
      break;
    }
    if (!res.stopped) {
      oc.eval = evaluate(*skill, res.policy_function(*skill), res.value, prof.eval);
      spdlog::info("{}: success rate {:.3f} over {} starts, value prediction {:.3f} over {} pairs ({:.1f} s)", names[i],
                   oc.eval->success_rate, oc.eval->starts, oc.eval->value_prediction, oc.eval->pairs, oc.eval->seconds);
    }
    store::Model model = make_store_model(*skill, prof, res, oc.eval, res.seconds);
    store::save_model(oc.file, model);
    oc.saved = true;
    spdlog::info("{}: saved {} ({} iterations, {:.1f} s)", names[i], oc.file.string(), res.iterations, res.seconds);
    out.push_back(oc);
    if (res.stopped) break;
    trained.push_back({std::move(skill), std::move(model), oc});
  }
  return out;
}

void validate(const ReevaluateRequest& request) {
  check_range("--backups", request.backups, 1, 100000);
  if (request.steps) check_range("--steps", *request.steps, 1, 10000);
  if (request.tolerance) check_range("--tolerance", *request.tolerance, 0.0, 1.0, true, true);
}

ReevaluateOutcome reevaluate_skill(const std::filesystem::path& dir, const std::string& skill, const ReevaluateRequest& request) {
  validate(request);
  store::Model model = store::load_skill(dir, skill, {"value", "advantage"});
  const policy::SkillModel m = policy::skill_model_from(model);
  const nlohmann::json training = model.metadata.value("training", nlohmann::json::object());
  const TtpiConfig defaults;
  EvaluationSettings s;
  s.max_backups = request.backups;
  const int final_steps = training.value("final_evaluation_steps", 0);
  s.steps = request.steps.value_or(final_steps > 0 ? final_steps : training.value("evaluation_steps", defaults.evaluation_steps));
  const double trained_tolerance = training.value("evaluation_tolerance", 0.0);
  s.tolerance = request.tolerance.value_or(trained_tolerance > 0.0 ? trained_tolerance : 1e-2);
  s.cross = cross_options_from_json(training.value("value_cross", nlohmann::json::object()), model.skill + " training.value_cross");
  s.value_round = training.value("value_round", defaults.value_round);
  s.value_rank = training.value("value_rank", defaults.value_rank);
  s.seed = model.metadata.value("seed", defaults.seed);

  const tt::Grid& sg = m.skill->state_grid();
  std::mt19937_64 rng(derive_seed(s.seed, 0, 98));
  const int points = training.value("residual_points", defaults.residual_points);
  const policy::Lookahead look{m.skill.get(), &m.policy_value, {}};
  const bool refine = model.metadata.value("policy", nlohmann::json::object()).value("refine", true);
  PolicyEvaluation evaluation(*m.skill, random_nodes(sg, points, rng));
  EvaluationStats es;
  spdlog::info("{}: evaluating the stored policy ({} steps per backup, at most {} backups, tolerance {:.3g} of V's range)", skill, s.steps,
               s.max_backups, s.tolerance);
  tt::TensorTrain v = evaluation.run(m.policy, refine ? &look : nullptr, m.value, s, 0, es);
  spdlog::info("{}: V rank {} ({} backups, {} evals; error bound {:.2g}, Bellman residual {:.2g} of the range); {:.1f} s", skill, v.max_rank(),
               es.backups, es.cross.evaluations, es.error_bound, es.bellman_residual, es.seconds);

  ReevaluateOutcome out;
  out.file = store::model_path(dir, skill);
  out.steps = s.steps;
  out.stats = es;
  EvalConfig ec;
  if (model.metadata.contains("evaluation")) ec = eval_config_from_json(model.metadata["evaluation"], ec);
  out.eval = evaluate(*m.skill, m.policy_function(), v, ec);
  spdlog::info("{}: success rate {:.3f} over {} starts, value prediction {:.3f} over {} pairs ({:.1f} s)", skill, out.eval.success_rate,
               out.eval.starts, out.eval.value_prediction, out.eval.pairs, out.eval.seconds);

  if (!model.tensors.count("policy_value")) model.tensors["policy_value"] = {sg, m.policy_value};
  model.tensors["value"] = {sg, v};
  nlohmann::json fe = final_evaluation_json(es.backups, s.steps, es.error_bound, es.bellman_residual, es.seconds);
  fe["by"] = "lsp-train evaluate";
  model.metadata["final_evaluation"] = fe;
  model.metadata["ranks"]["value"] = v.ranks();
  write_metrics(out.eval, model.metadata["metrics"]);
  store::remove_stale_temp_files(dir);
  store::save_model(out.file, model);
  return out;
}

}  // namespace lsp::trainer
