// lsp-train: trains skills with TTPI into the model store (train), evaluates a stored skill (eval),
// evaluates a stored policy's value again (evaluate), prints a stored model's metadata (info) and
// lists the store (list). Exit codes: 0 success, 2 bad
// input (one-line message naming the flag and the allowed range), 1 any other failure.

#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "common/base/allocator.hpp"
#include "common/policy/skill_model.hpp"
#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "trainer/lsp_train/physics_eval.hpp"
#include "trainer/ttpi/metrics.hpp"
#include "trainer/ttpi/profiles.hpp"
#include "trainer/ttpi/skill_store.hpp"

namespace fs = std::filesystem;
using namespace lsp;

namespace {

/// Bad caller input: reported as one line, exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

void check_skill(const std::string& skill, bool allow_all) {
  for (const auto& n : skills::skill_names())
    if (n == skill) return;
  if (allow_all && skill == "all") return;
  std::string allowed;
  for (const auto& n : skills::skill_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw InputError("SKILL: unknown skill '" + skill + "'; allowed: " + allowed + (allow_all ? ", all" : ""));
}

void set_threads(int threads) {
  if (threads < 0 || threads > 1024) throw InputError("--threads = " + std::to_string(threads) + " is out of range; allowed [0, 1024] (0 = all cores)");
  if (threads > 0) omp_set_num_threads(threads);
}

// Creates the store directory if needed and proves it writable by creating and removing a file.
void check_writable_store(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw InputError("--store: '" + dir.string() + "' is not a directory and cannot be created");
  const fs::path probe = dir / (".lsp-train-probe." + std::to_string(static_cast<long>(::getpid())));
  {
    std::ofstream f(probe);
    if (!f || !(f << "x") || !f.flush()) {
      fs::remove(probe, ec);
      throw InputError("--store: directory '" + dir.string() + "' is not writable; need a writable directory");
    }
  }
  fs::remove(probe, ec);
}

void check_store_dir(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError("--store: '" + dir.string() + "' is not a directory");
}

int run_train(const std::vector<std::string>& requested, const fs::path& store, const trainer::TrainRequest& req, int threads) {
  for (const auto& s : requested) check_skill(s, requested.size() == 1);
  set_threads(threads);
  const std::vector<std::string> names = requested.front() == "all" ? skills::skill_names() : requested;
  // Validate every flag before touching the store or training anything.
  try {
    for (const auto& n : names) trainer::resolve_profile(n, req);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  check_writable_store(store);
  std::signal(SIGINT, on_sigint);
  const auto outcomes = trainer::train_skills(names, store, req, [] {
    if (g_interrupted) spdlog::warn("interrupted: stopping after the current iteration");
    return g_interrupted != 0;
  });
  std::signal(SIGINT, SIG_DFL);
  double total = 0.0;
  for (const auto& o : outcomes) {
    if (o.shared_from.empty()) total += o.train_seconds;
    std::string what = o.saved ? "saved " + o.file.string() : "not saved (old file untouched)";
    if (!o.shared_from.empty()) what += " (shared from " + o.shared_from + ")";
    std::string metrics;
    if (o.eval)
      metrics = fmt::format(", success {:.3f}, value prediction {:.3f}", o.eval->success_rate, o.eval->value_prediction);
    std::printf("%-6s %3d iterations %7.1f s%s%s: %s\n", o.skill.c_str(), o.iterations, o.train_seconds, metrics.c_str(),
                o.stopped ? " (stopped early)" : "", what.c_str());
  }
  std::printf("total training time %.1f s\n", total);
  return g_interrupted ? 130 : 0;
}

// The failed starts as CSV: one row per start, its state and its final state, columns named by the
// skill's state axes.
void write_failures(const fs::path& file, const skills::Skill& skill, const trainer::EvalResult& r) {
  std::ofstream f(file);
  if (!f) throw InputError("--failures: cannot write '" + file.string() + "'");
  const tt::Grid& g = skill.state_grid();
  for (int k = 0; k < g.dims(); ++k) f << "start_" << g.axis(k).name() << ",";
  for (int k = 0; k < g.dims(); ++k) f << "final_" << g.axis(k).name() << (k + 1 < g.dims() ? "," : "\n");
  f.precision(17);
  for (Eigen::Index p = 0; p < r.failed_starts.rows(); ++p) {
    for (int k = 0; k < g.dims(); ++k) f << r.failed_starts(p, k) << ",";
    for (int k = 0; k < g.dims(); ++k) f << r.failed_finals(p, k) << (k + 1 < g.dims() ? "," : "\n");
  }
  if (!f.flush()) throw InputError("--failures: writing '" + file.string() + "' failed");
}

int run_eval(const std::string& skill, const fs::path& store, std::optional<int> starts, std::optional<int> pairs, std::optional<std::uint64_t> seed,
             std::optional<int> horizon, std::optional<double> fraction, const std::string& format, int threads, const std::string& failures) {
  check_skill(skill, false);
  set_threads(threads);
  if (format != "text" && format != "json") throw InputError("--format = '" + format + "' is not allowed; allowed: text, json");
  try {
    trainer::EvalConfig flags;
    flags.starts = starts.value_or(flags.starts), flags.pairs = pairs.value_or(flags.pairs);
    flags.start_fraction = fraction.value_or(flags.start_fraction);
    check_field(trainer::eval_fields(), "starts", flags, "--starts");
    check_field(trainer::eval_fields(), "pairs", flags, "--pairs");
    check_field(trainer::eval_fields(), "start_fraction", flags, "--start-fraction");
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (horizon && (*horizon < 1 || *horizon > 10000000)) throw InputError("--horizon = " + std::to_string(*horizon) + " is out of range; allowed [1, 1e7]");
  check_store_dir(store);
  const policy::SkillModel m = policy::load_skill_model(store, skill);
  trainer::EvalConfig cfg;
  cfg.starts = 1000;
  cfg.pairs = 1000;
  if (m.metadata.contains("evaluation")) cfg = trainer::eval_config_from_json(m.metadata["evaluation"], cfg);
  cfg.starts = starts.value_or(1000);
  cfg.pairs = pairs.value_or(1000);
  if (seed) cfg.seed = *seed;
  if (horizon) cfg.rollout.steps = *horizon;
  if (fraction) cfg.start_fraction = cfg.pair_fraction = *fraction;
  const trainer::EvalResult r = trainer::evaluate(*m.skill, m.policy_function(), m.value, cfg);
  if (!failures.empty()) write_failures(failures, *m.skill, r);
  const nlohmann::json metrics = m.metadata.value("metrics", nlohmann::json::object());
  const double train_seconds = metrics.value("train_seconds", 0.0);
  if (format == "json") {
    nlohmann::json j = {{"skill", skill},
                        {"success_rate", r.success_rate},
                        {"value_prediction", r.value_prediction},
                        {"starts", r.starts},
                        {"pairs", r.pairs},
                        {"train_seconds", train_seconds},
                        {"mean_return", r.mean_return},
                        {"horizon_steps", cfg.rollout.steps},
                        {"seed", cfg.seed},
                        {"eval_seconds", r.seconds}};
    if (r.starts > 0) trainer::write_final_errors(r, j);
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s: success rate %.3f over %d starts, value prediction %.3f over %d pairs (horizon %d steps, seed %llu); trained in %.1f s; eval %.1f s\n",
                skill.c_str(), r.success_rate, r.starts, r.value_prediction, r.pairs, cfg.rollout.steps,
                static_cast<unsigned long long>(cfg.seed), train_seconds, r.seconds);
    if (r.starts > 0) std::printf("%s: %s over the starts\n", skill.c_str(), trainer::final_errors_text(r).c_str());
  }
  return 0;
}

// With --physics: one row per staged start that failed in MuJoCo or in the analytic model: the start
// as staged, both outcomes, how the MuJoCo segment ended, both final states, and what happened on the
// way (clipped hand commands, transfers, the periods each geom pair touched, "a|b:n" joined by ';').
void write_physics_failures(const fs::path& file, const skills::Skill& skill, const trainer::PhysicsEvalResult& r) {
  std::ofstream f(file);
  if (!f) throw InputError("--failures: cannot write '" + file.string() + "'");
  const tt::Grid& g = skill.state_grid();
  f << "start,";
  for (int k = 0; k < g.dims(); ++k) f << "start_" << g.axis(k).name() << ",";
  f << "analytic_success,physics_success,end,sim_s,";
  for (int k = 0; k < g.dims(); ++k) f << "final_" << g.axis(k).name() << ",";
  for (int k = 0; k < g.dims(); ++k) f << "analytic_final_" << g.axis(k).name() << ",";
  f << "periods,clipped_reach,clipped_box,clipped_speed,clipped_rate,transfers,contacts\n";
  f.precision(9);
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    const sim::TrialOutcome& t = r.trials[i];
    const bool a = i < r.analytic_ok.size() && r.analytic_ok[i];
    if (a && t.success) continue;
    f << i << ",";
    for (int k = 0; k < g.dims(); ++k) f << t.start(k) << ",";
    f << a << "," << t.success << "," << t.end << "," << t.sim_s << ",";
    for (int k = 0; k < g.dims(); ++k) f << t.final(k) << ",";
    for (int k = 0; k < g.dims(); ++k) f << r.analytic_final(static_cast<Eigen::Index>(i), k) << ",";
    f << t.periods << "," << t.clipped_reach << "," << t.clipped_box << "," << t.clipped_speed << "," << t.clipped_rate << "," << t.transfers << ",";
    std::string contacts;
    for (const auto& [pair, n] : t.contacts) contacts += (contacts.empty() ? "" : ";") + pair + ":" + std::to_string(n);
    f << contacts << "\n";
  }
  if (!f.flush()) throw InputError("--failures: writing '" + file.string() + "' failed");
}

// With --physics: the trajectory samples (20 Hz) of every start that failed in MuJoCo.
void write_physics_trace(const fs::path& file, const trainer::PhysicsEvalResult& r) {
  std::ofstream f(file);
  if (!f) throw InputError("--trace: cannot write '" + file.string() + "'");
  f << "start,t,object_x,object_y,object_z,object_roll,object_pitch,object_yaw,hand_x,hand_y,hand_z,hand_roll,hand_pitch,hand_yaw,tool_x,tool_y,tool_yaw\n";
  f.precision(9);
  for (std::size_t i = 0; i < r.trials.size(); ++i)
    for (const sim::Sample& s : r.trials[i].samples) {
      f << i << "," << s.t;
      for (int k = 0; k < 6; ++k) f << "," << s.object(k);
      for (int k = 0; k < 6; ++k) f << "," << s.hand(k);
      for (int k = 0; k < 3; ++k) f << "," << s.tool(k);
      f << "\n";
    }
  if (!f.flush()) throw InputError("--trace: writing '" + file.string() + "' failed");
}

// `eval SKILL --physics`: the policy alone in MuJoCo next to its analytic rollouts from the same starts.
int run_physics_eval(const std::string& skill, const fs::path& store, const fs::path& domains, const std::string& domain,
                     std::optional<int> starts, std::optional<std::uint64_t> seed, std::optional<int> horizon, std::optional<double> fraction,
                     const std::string& format, int threads, const std::string& failures, const std::string& trace) {
  check_skill(skill, false);
  set_threads(threads);
  if (format != "text" && format != "json") throw InputError("--format = '" + format + "' is not allowed; allowed: text, json");
  if (starts && (*starts < 1 || *starts > 100000)) throw InputError("--starts = " + std::to_string(*starts) + " is out of range; allowed [1, 1e5] with --physics");
  if (horizon && (*horizon < 1 || *horizon > 100000)) throw InputError("--horizon = " + std::to_string(*horizon) + " is out of range; allowed [1, 1e5] with --physics");
  if (fraction && !(*fraction > 0 && *fraction <= 1)) throw InputError("--start-fraction = " + std::to_string(*fraction) + " is out of range; allowed (0, 1]");
  check_store_dir(store);
  const policy::SkillModel m = policy::load_skill_model(store, skill);
  trainer::EvalConfig stored;
  if (m.metadata.contains("evaluation")) stored = trainer::eval_config_from_json(m.metadata["evaluation"], stored);
  trainer::PhysicsEvalConfig c;
  try {
    c.domain = domain.empty() ? trainer::domain_for_skill(domains, skill) : domains / domain;
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (!fs::exists(c.domain / "geometry.json")) throw InputError("--domain: " + (c.domain / "geometry.json").string() + " does not exist");
  c.starts = starts.value_or(200);
  c.seed = seed.value_or(stored.seed);
  c.start_fraction = fraction.value_or(stored.start_fraction);
  c.horizon_steps = horizon.value_or(stored.rollout.steps);
  const trainer::PhysicsEvalResult r = trainer::physics_eval(m, c);
  if (!failures.empty()) write_physics_failures(failures, *m.skill, r);
  if (!trace.empty()) write_physics_trace(trace, r);
  if (format == "json") {
    nlohmann::json ends = nlohmann::json::object();
    for (const auto& [k, v] : r.ends) ends[k] = v;
    std::cout << nlohmann::json{{"skill", skill}, {"domain", r.domain}, {"starts", r.starts}, {"drawn", r.drawn}, {"staged", r.staged},
                                {"analytic_success", r.analytic_success}, {"physics_success", r.physics_success},
                                {"analytic_only", r.analytic_only}, {"physics_only", r.physics_only}, {"ends", ends},
                                {"horizon_steps", c.horizon_steps}, {"seed", c.seed}, {"start_fraction", c.start_fraction},
                                {"sim_s", r.sim_s}, {"eval_seconds", r.seconds}}
                     .dump()
              << "\n";
  } else {
    std::string ends;
    for (const auto& [k, v] : r.ends) ends += (ends.empty() ? "" : ", ") + k + " " + std::to_string(v);
    std::printf("%s in MuJoCo (%s scene): success %.3f, analytic %.3f over %d starts (of %d drawn: those the scene can show; analytic "
                "only %d, MuJoCo only %d; ends: %s); horizon %d steps, seed %llu, start fraction %g; %.0f s simulated in %.1f s\n",
                skill.c_str(), r.domain.c_str(), r.physics_success, r.analytic_success, r.staged, r.drawn, r.analytic_only, r.physics_only,
                ends.c_str(), c.horizon_steps, static_cast<unsigned long long>(c.seed), c.start_fraction, r.sim_s, r.seconds);
  }
  return 0;
}

int run_evaluate(const std::string& skill, const fs::path& store, const trainer::ReevaluateRequest& req, int threads) {
  check_skill(skill, false);
  set_threads(threads);
  try {
    trainer::validate(req);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  check_store_dir(store);
  check_writable_store(store);
  const trainer::ReevaluateOutcome o = trainer::reevaluate_skill(store, skill, req);
  std::printf("%s: V^pi by %d backups x %d steps (error bound %.2g, Bellman residual %.2g of V's range, %.1f s); success %.3f, value "
              "prediction %.3f: saved %s\n",
              skill.c_str(), o.stats.backups, o.steps, o.stats.error_bound, o.stats.bellman_residual, o.stats.seconds, o.eval.success_rate,
              o.eval.value_prediction, o.file.string().c_str());
  return 0;
}

int run_info(const std::string& skill, const fs::path& store) {
  check_skill(skill, false);
  check_store_dir(store);
  const store::Model m = store::load_skill(store, skill, {"value", "advantage"});
  nlohmann::json j = m.metadata;
  j.erase("history");  // per-iteration log: long; the summary is in metrics
  j["file"] = store::model_path(store, skill).string();
  j["tensors"] = nlohmann::json::object();
  for (const auto& [name, t] : m.tensors) j["tensors"][name] = {{"sizes", t.tt.sizes()}, {"ranks", t.tt.ranks()}, {"parameters", t.tt.parameters()}};
  std::cout << j.dump(2) << "\n";
  return 0;
}

int run_list(const fs::path& store) {
  check_store_dir(store);
  for (const auto& name : store::list_models(store)) {
    std::string line = name;
    try {
      const store::Model m = store::load_skill(store, name);
      const nlohmann::json metrics = m.metadata.value("metrics", nlohmann::json::object());
      line += fmt::format("  profile {}  iterations {}  train {:.1f} s", m.metadata.value("profile", std::string("?")), metrics.value("iterations", 0),
                          metrics.value("train_seconds", 0.0));
      if (metrics.contains("success_rate")) line += fmt::format("  success {:.3f}", metrics["success_rate"].get<double>());
      if (metrics.contains("value_prediction")) line += fmt::format("  value prediction {:.3f}", metrics["value_prediction"].get<double>());
    } catch (const std::exception& e) {
      line += std::string("  (invalid: ") + e.what() + ")";
    }
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Idle OpenMP threads spin by default. On a machine shared with other jobs (the rule here) the
  // spinning threads of the many short parallel regions of a cross steal the cores from the working
  // ones: measured 4.7 s vs 0.2 s for `train pivot --profile tiny` at load 9 on 2 cores. libgomp reads
  // the policy once at load time, so set it and re-execute once, unless the caller chose a policy.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: then run with the default policy
  }
  lsp::keep_freed_memory();
  CLI::App app{"lsp-train: trains the LSP skill library with TTPI into the model store, evaluates and inspects it."};
  app.require_subcommand(1);

  std::string skill, store = "models/store", profile = "quick", format = "text";
  std::vector<std::string> train_names;
  int threads = 0;
  std::optional<int> iterations, rmax, nodes, backups, top_k, starts, pairs;
  std::optional<int> horizon;
  std::optional<int> evaluation_steps, final_backups, final_steps, patience;
  std::optional<bool> rest_start;
  std::optional<double> eps, fraction, evaluation_tolerance, value_round;
  std::optional<std::uint64_t> seed;

  auto* train = app.add_subcommand("train", "Train SKILL... (push, pivot, pull, pick, place) or all of them, in order; writes STORE/SKILL.h5 "
                                            "atomically. Ctrl-C stops after the current iteration and keeps the last completed model.");
  train->add_option("skill", train_names, "Skills to train: one or more of push, pivot, pull, pick, place, or all")->required();
  train->add_option("--store", store, "Model store directory (created if missing; must be writable)")->capture_default_str();
  train->add_option("--profile", profile, "Training profile: quick (whole library in minutes), paper (Table I targets), tiny (smoke test)")
      ->capture_default_str();
  train->add_option("--iterations", iterations, "Policy iterations, overrides the profile; [1, 100000]");
  train->add_option("--seed", seed, "Seed of every random choice, overrides the profile's (default 1)");
  train->add_option("--threads", threads, "OpenMP threads; 0 = all cores; [0, 1024]")->capture_default_str();
  train->add_option("--eps", eps, "TT-cross relative accuracy of V and A, overrides the profile; > 0");
  train->add_option("--rmax", rmax, "Largest TT rank of V and A, overrides the profile; >= 1");
  train->add_option("--nodes", nodes, "Nodes of every continuous state axis, overrides the profile; [2, 100000]");
  train->add_option("--backups", backups, "Most Bellman backups of V per policy iteration, overrides the profile; [1, 1000]");
  train->add_option("--evaluation-steps", evaluation_steps,
                    "Policy steps k of one backup (V <- k-step discounted reward + gamma^k V), overrides the profile; [1, 10000]");
  train->add_option("--evaluation-tolerance", evaluation_tolerance,
                    "Stop a policy evaluation once the bound on |V - V^pi| is at most this fraction of V's range (0 = always the most "
                    "backups), overrides the profile; [0, 1)");
  train->add_option("--patience", patience,
                    "Stop after this many iterations without a new best validation success (0 = never), overrides the profile; [0, 100000]");
  train->add_option("--rest-start", rest_start,
                    "true: start V from the value of resting forever, max_a r(s, a) / (1 - gamma); false: from 0 (the reference TTPI); "
                    "overrides the profile");
  train->add_option("--value-round", value_round, "Relative SVD rounding of V after each cross (Frobenius), overrides the profile; [0, 1)");
  train->add_option("--final-backups", final_backups,
                    "Most backups of the final evaluation of the kept policy (0 = none), overrides the profile; [0, 100000]");
  train->add_option("--final-steps", final_steps, "Policy steps of one final-evaluation backup, overrides the profile; [1, 10000]");
  train->add_option("--top-k", top_k, "Beam width of the policy's top-k search over actions, overrides the profile; [1, 1000000]");

  auto* eval = app.add_subcommand("eval", "Evaluate a stored skill: success rate over random starts (rollouts of its TT policy) and value "
                                          "prediction over random state pairs (sign of V(x1) - V(x2) vs sign of Rc(x1) - Rc(x2)).");
  eval->add_option("skill", skill, "Skill: push, pivot, pull, pick, place")->required();
  eval->add_option("--store", store, "Model store directory")->capture_default_str();
  eval->add_option("--starts", starts, "Random starts for the success rate; [0, 1e7] (default 1000)");
  eval->add_option("--pairs", pairs, "Random state pairs for the value prediction; [0, 1e7] (default 1000)");
  eval->add_option("--seed", seed, "Seed of the random starts and pairs (default: the one stored with the model, 7)");
  eval->add_option("--horizon", horizon, "Rollout length in steps (of the skill's dt); [1, 1e7] (default: the one stored with the model)");
  eval->add_option("--start-fraction", fraction,
                   "Draw starts and pairs from the centred fraction of every continuous state axis; (0, 1] (default: the stored one, 1 = the whole domain)");
  eval->add_option("--format", format, "Output: text or json")->capture_default_str();
  std::string failures;
  eval->add_option("--failures", failures,
                   "Write the starts that failed and their final states to this CSV file (state axes in their units); with --physics the "
                   "staged starts that failed in MuJoCo or in the model, with how the segment ended, clipped hand commands, transfers and contacts");
  std::string trace;
  eval->add_option("--trace", trace, "With --physics: write the trajectories (20 Hz object, hand and hook poses) of the starts that failed in MuJoCo to this CSV file");
  eval->add_option("--threads", threads, "OpenMP threads; 0 = all cores; [0, 1024]")->capture_default_str();
  bool physics = false;
  fs::path domains_dir = "models/domains";
  std::string physics_domain;
  eval->add_flag("--physics", physics,
                 "Run the policy alone in MuJoCo instead (the model gap): each start staged in a domain's scene, closed-loop at 100 Hz "
                 "for --horizon x dt simulated seconds, beside the analytic rollouts from the same starts as staged; --starts default 200, "
                 "--pairs unused");
  eval->add_option("--domains", domains_dir, "With --physics: directory of the domain folders")->capture_default_str();
  eval->add_option("--domain", physics_domain,
                   "With --physics: the domain whose scene (geometry.json) the trials run in (default: the first, by name, with an operator "
                   "running the skill)");

  trainer::ReevaluateRequest reeval;
  std::optional<int> reeval_steps;
  std::optional<double> reeval_tolerance;
  auto* evaluate = app.add_subcommand("evaluate", "Evaluate a stored skill's policy again into its value V (V^pi, paper Eq. 14) with "
                                                  "k-step Bellman backups from the stored V; rewrites STORE/SKILL.h5 atomically with "
                                                  "the new V and metrics (the policy is unchanged).");
  evaluate->add_option("skill", skill, "Skill: push, pivot, pull, pick, place")->required();
  evaluate->add_option("--store", store, "Model store directory (must be writable)")->capture_default_str();
  evaluate->add_option("--backups", reeval.backups, "Most backups; [1, 100000]")->capture_default_str();
  evaluate->add_option("--steps", reeval_steps, "Policy steps of one backup; [1, 10000] (default: the model's final evaluation steps)");
  evaluate->add_option("--tolerance", reeval_tolerance,
                       "Stop once the bound on |V - V^pi| is at most this fraction of V's range; (0, 1) (default: the model's, else 0.01)");
  evaluate->add_option("--threads", threads, "OpenMP threads; 0 = all cores; [0, 1024]")->capture_default_str();

  auto* info = app.add_subcommand("info", "Print a stored model's metadata: spaces, ranks, training config, metrics.");
  info->add_option("skill", skill, "Skill: push, pivot, pull, pick, place")->required();
  info->add_option("--store", store, "Model store directory")->capture_default_str();

  auto* list = app.add_subcommand("list", "List the skills in the store with their training metrics.");
  list->add_option("--store", store, "Model store directory")->capture_default_str();

  auto* names = app.add_subcommand("skills", "Print the name of every skill lsp-train can train, one per line, in library order.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "lsp-train: error: %s\n", e.what());
    return 2;
  }

  try {
    if (*train) {
      trainer::TrainRequest req;
      req.profile = profile;
      req.iterations = iterations;
      req.seed = seed;
      req.eps = eps;
      req.rmax = rmax;
      req.nodes = nodes;
      req.backups = backups;
      req.evaluation_steps = evaluation_steps;
      req.evaluation_tolerance = evaluation_tolerance;
      req.final_backups = final_backups;
      req.value_round = value_round;
      req.patience = patience;
      req.rest_start = rest_start;
      req.final_steps = final_steps;
      req.top_k = top_k;
      return run_train(train_names, store, req, threads);
    }
    if (*eval && !physics && !trace.empty()) throw InputError("--trace is used with --physics only");
    if (*eval && physics) return run_physics_eval(skill, store, domains_dir, physics_domain, starts, seed, horizon, fraction, format, threads, failures, trace);
    if (*eval) return run_eval(skill, store, starts, pairs, seed, horizon, fraction, format, threads, failures);
    if (*evaluate) {
      reeval.steps = reeval_steps;
      reeval.tolerance = reeval_tolerance;
      return run_evaluate(skill, store, reeval, threads);
    }
    if (*info) return run_info(skill, store);
    if (*list) return run_list(store);
    if (*names) {
      for (const auto& n : skills::skill_names()) std::printf("%s\n", n.c_str());
      return 0;
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "lsp-train: error: %s\n", e.what());
    return 2;
  } catch (const store::StoreError& e) {
    std::fprintf(stderr, "lsp-train: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lsp-train: failed: %s\n", e.what());
    return 1;
  }
  return 1;
}
