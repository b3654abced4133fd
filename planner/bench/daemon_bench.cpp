// `lsp-plan-bench daemon`: starts lsp-plannerd on a socket in a fresh temporary directory with a
// store, then drives it with 1, 4 and 16 concurrent clients sending `plan` requests for random targets
// on all three domains; reports throughput (plans/s), latency p50/p99 and failed requests, and stops
// the daemon with SIGTERM (it must exit 0).
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "planner/bench/load_generator.hpp"
#include "planner/rpc/rpc_client.hpp"
#include "planner/bench/bench_planning.hpp"
#include "planner/bench/benchmark_data.hpp"
#include "common/report/bench_report.hpp"
#include "planner/bench/commands.hpp"

namespace lsp::planner {
namespace {

using report::fixed;

struct DaemonConfig {
  std::filesystem::path store = bench::default_store_dir();
  std::filesystem::path domains = bench::default_domains_dir();
  std::string train_profile = "quick";
  std::string plannerd = LSP_PLANNERD_BINARY;
  std::vector<int> clients = {1, 4, 16};
  int requests = 50;
  int solutions = 1;
  int max_iterations = 100;
  int daemon_threads = 2;
  /// Request modes measured: "both", "true" (converged plans, the default request) or "false".
  std::string converge = "both";
  int timeout_ms = 30000;
  std::uint64_t seed = 1;
  std::string csv, svg;
};

// The service's targets with 16 clients: throughput (plans/s) and p99 latency (ms).
constexpr double kThroughputTarget = 200.0, kP99TargetMs = 100.0;

// A child lsp-plannerd; the destructor stops it (SIGTERM, then SIGKILL after 10 s) if still running.
class Daemon {
 public:
  Daemon(const DaemonConfig& cfg, const std::string& socket) {
    const std::vector<std::string> args = {cfg.plannerd, "--store", cfg.store.string(), "--domains", cfg.domains.string(), "--socket", socket,
                                           "--threads", std::to_string(cfg.daemon_threads), "--log-level", "warn"};
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("cannot fork to start '" + cfg.plannerd + "'");
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Daemon() {
    if (pid_ > 0) stop(10000);
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Non-negative exit code once it has exited, -1 while running, 128 + signal when killed.
  int poll() {
    if (pid_ <= 0) return status_;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      pid_ = -1;
    }
    return pid_ > 0 ? -1 : status_;
  }
  /// SIGTERM, wait up to timeout_ms, then SIGKILL; returns the exit code (as poll()).
  int stop(int timeout_ms) {
    if (poll() >= 0) return status_;
    kill(pid_, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (poll() < 0 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (poll() < 0) {
      kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
      pid_ = -1;
      status_ = 128 + SIGKILL;
    }
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

// A fresh private directory under $TMPDIR (or /tmp), removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/lsp-bench-daemon-XXXXXX";
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory from '" + tmpl + "'");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

void wait_ready(Daemon& d, const std::string& socket, int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string last = "no answer";
  while (std::chrono::steady_clock::now() < until) {
    const int code = d.poll();
    if (code >= 0) throw std::runtime_error("lsp-plannerd exited with code " + std::to_string(code) + " before serving (see its stderr above)");
    try {
      planner::RpcClient c(socket, 2000);
      const nlohmann::json r = c.call("domains");
      if (r.contains("result")) return;
      last = r.dump();
    } catch (const std::exception& e) {
      last = e.what();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  throw std::runtime_error("lsp-plannerd did not answer on '" + socket + "' within " + std::to_string(timeout_ms) + " ms: " + last);
}

nlohmann::json pose(const Eigen::VectorXd& v, int first) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) a.push_back(v(first + i));
  return a;
}

void run(const DaemonConfig& cfg) {
  std::vector<planner::PlanningDomain> domains;
  std::vector<bench::TargetRanges> ranges;
  for (const auto& name : bench::domain_names()) {
    domains.push_back(planner::load_planning_domain(cfg.domains / name));
    ranges.push_back(bench::load_benchmarks(cfg.domains / name).targets);
  }
  bench::ensure_store(cfg.store, bench::skills_for(domains), cfg.train_profile, cfg.seed);

  TempDir tmp;
  const std::string socket = (tmp.path / "plannerd.sock").string();
  spdlog::info("starting {} on {}", cfg.plannerd, socket);
  Daemon daemon(cfg, socket);
  wait_ready(daemon, socket, 120000);

  // Targets are drawn from the client's own generator: thread-safe, and reproducible per (seed, client).
  bool converge = true;
  const planner::RequestMaker make = [&](int client, int index, std::mt19937_64& rng) {
    const std::size_t k = static_cast<size_t>(client + index) % domains.size();
    const planner::PlanningDomain& d = domains[k];
    const planner::Target t = bench::random_target(ranges[k], d.geometry, rng, index % 2 == 0);
    nlohmann::json params = {{"domain", d.name},
                             {"target", {{"object", pose(t.value, planner::kOx)}}},
                             {"solutions", cfg.solutions},
                             {"max_iterations", cfg.max_iterations},
                             {"seed", index}};
    if (!converge) params["converge"] = false;
    return std::make_pair(std::string("plan"), params);
  };
  std::atomic<long> unsolved{0};
  // The daemon's own planning time per request (stats.elapsed_ms), to tell planning from queueing.
  std::mutex server_mutex;
  std::vector<double> server_ms;
  const planner::ResultCheck check = [&](const std::string&, const nlohmann::json& result) {
    if (!result.is_object() || !result.contains("solutions") || !result["solutions"].is_array()) return false;
    if (result["solutions"].empty()) ++unsolved;
    const nlohmann::json stats = result.value("stats", nlohmann::json::object());
    if (stats.is_object() && stats.contains("elapsed_ms") && stats["elapsed_ms"].is_number()) {
      std::lock_guard<std::mutex> lock(server_mutex);
      server_ms.push_back(stats["elapsed_ms"].get<double>());
    }
    return true;
  };

  report::Table raw;
  raw.columns = {"converge", "clients", "requests", "failed", "unsolved", "elapsed_s", "throughput_per_s", "p50_ms", "p90_ms", "p99_ms", "server_p50_ms"};
  report::Table t;
  t.columns = {"converge", "clients", "requests", "failed", "no solution", "plans/s", "target plans/s", "p50 (ms)", "p99 (ms)", "target p99 (ms)",
               "planning p50 (ms, daemon's elapsed_ms)"};
  std::vector<planner::LoadReport> reports;
  std::vector<std::string> groups;
  std::vector<bool> modes;
  if (cfg.converge != "false") modes.push_back(true);
  if (cfg.converge != "true") modes.push_back(false);
  for (const bool mode : modes)
  for (int c : cfg.clients) {
    converge = mode;
    const std::string mode_name = mode ? "yes" : "no";
    planner::LoadConfig lc;
    lc.clients = c;
    lc.requests_per_client = cfg.requests;
    lc.timeout_ms = cfg.timeout_ms;
    lc.seed = cfg.seed;
    unsolved = 0;
    server_ms.clear();
    const planner::LoadReport r = planner::run_load(socket, lc, make, check);
    for (const auto& e : r.first_errors) spdlog::warn("{} clients: {}", c, e);
    spdlog::info("converge {}, {} clients: {} requests, {} failed, {:.1f} plans/s, p50 {:.1f} ms, p99 {:.1f} ms", mode_name, c, r.requests, r.failed,
                 r.throughput_per_s, r.p50_ms, r.p99_ms);
    raw.add_row({mode ? "true" : "false", std::to_string(c), std::to_string(r.requests), std::to_string(r.failed), std::to_string(unsolved.load()), fixed(r.elapsed_s, 4),
                 fixed(r.throughput_per_s, 3), fixed(r.p50_ms, 3), fixed(r.p90_ms, 3), fixed(r.p99_ms, 3), fixed(report::median(server_ms), 3)});
    const bool target_row = c == 16;
    t.add_row({mode_name, std::to_string(c), std::to_string(r.requests), std::to_string(r.failed), std::to_string(unsolved.load()), fixed(r.throughput_per_s, 1),
               target_row ? "≥ " + fixed(kThroughputTarget, 0) : "—", fixed(r.p50_ms, 1), fixed(r.p99_ms, 1),
               target_row ? "< " + fixed(kP99TargetMs, 0) : "—", fixed(report::median(server_ms), 1)});
    reports.push_back(r);
    groups.push_back(std::to_string(c) + " clients" + (modes.size() > 1 ? (mode ? ", converged" : ", first plan") : ""));
  }
  const int code = daemon.stop(30000);
  std::cout << "\nlsp-plannerd under load — plan requests (converge: yes = resumed to convergence (default), no = \"converge\": false; "
            << cfg.solutions << " solution(s), " << cfg.max_iterations
            << " MCTS iterations) for random targets on npm, ppm, pm; daemon threads " << cfg.daemon_threads << "\n\n";
  report::print_markdown(t, std::cout);
  std::cout << "\nlsp-plannerd exit code after SIGTERM: " << code << (code == 0 ? " (clean)" : " (NOT clean)") << "\n";
  if (!cfg.csv.empty()) report::write_csv(raw, cfg.csv);
  if (!cfg.svg.empty()) {
    report::BarChart thr{"lsp-plannerd throughput", "plans/s", {}, {}, false};
    report::BarChart lat{"lsp-plannerd latency", "latency (ms)", {}, {}, true};
    report::BarSeries s_thr{"plans/s", {}, {}}, s50{"p50", {}, {}}, s99{"p99", {}, {}};
    for (size_t i = 0; i < reports.size(); ++i) {
      const std::string& g = groups[i];
      thr.groups.push_back(g), lat.groups.push_back(g);
      s_thr.values.push_back(reports[i].throughput_per_s);
      s50.values.push_back(reports[i].p50_ms), s99.values.push_back(reports[i].p99_ms);
    }
    thr.series = {s_thr};
    lat.series = {s50, s99};
    report::write_svg(std::vector<report::BarChart>{thr, lat}, cfg.svg);
  }
  if (code != 0) throw std::runtime_error("lsp-plannerd exited with code " + std::to_string(code) + " after SIGTERM");
}

}  // namespace

void add_daemon_bench(CLI::App& app) {
  auto cfg = std::make_shared<DaemonConfig>();
  CLI::App* sub = app.add_subcommand(
      "daemon",
      "lsp-plannerd on a temporary socket, 1/4/16 concurrent clients sending plan requests for random targets on npm, ppm and "
      "pm: throughput (plans/s), latency p50/p99 (ms, client round trip), failed requests; targets with 16 clients: >= 200 plans/s, "
      "p99 < 100 ms, 0 failures");
  sub->add_option("--store", cfg->store, "model store the daemon loads (missing skills are trained with --train-profile) (default: models/store)");
  sub->add_option("--domains", cfg->domains, "directory of the domain folders (default: models/domains)");
  sub->add_option("--train-profile", cfg->train_profile, "TTPI profile for skills missing from the store: quick, paper, tiny (default: quick)")
      ->check(CLI::IsMember({"quick", "paper", "tiny"}));
  sub->add_option("--plannerd", cfg->plannerd, "the lsp-plannerd binary (default: the one built with this lsp-plan-bench)");
  sub->add_option("--clients", cfg->clients, "concurrent client counts to run, each in [1, 1024] (default: 1 4 16)")->check(CLI::Range(1, 1024));
  sub->add_option("--requests", cfg->requests, "plan requests per client, [1, 1e7] (default: 50)")->check(CLI::Range(1, 10000000));
  sub->add_option("--solutions", cfg->solutions, "solutions per plan request, [1, 100] (default: 1: the first plan, as a robot stack asks)")
      ->check(CLI::Range(1, 100));
  sub->add_option("--max-iterations", cfg->max_iterations, "MCTS iterations per plan request, [1, 1e6] (default: 100)")->check(CLI::Range(1, 1000000));
  sub->add_option("--converge", cfg->converge,
                  "request modes to measure: true (plans resumed to convergence, the default request), false (requests with "
                  "\"converge\": false: the first subgoals within 0.01 of the target), both (default: both)")
      ->check(CLI::IsMember({"both", "true", "false"}));
  sub->add_option("--threads", cfg->daemon_threads, "worker threads of lsp-plannerd (its --threads), [1, 256] (default: 2 = the cores here)")
      ->check(CLI::Range(1, 256));
  sub->add_option("--timeout-ms", cfg->timeout_ms, "limit on each reply wait, ms (a timeout is a failed request), [1, 3600000] (default: 30000)")
      ->check(CLI::Range(1, 3600000));
  sub->add_option("--seed", cfg->seed, "seed of the client generators (client c draws its targets with seed + c) (default: 1)");
  sub->add_option("--csv", cfg->csv, "write the raw rows: converge, clients, requests, failed, unsolved (plans with no solution), elapsed_s, throughput_per_s, p50_ms, p90_ms, p99_ms (client round trip), server_p50_ms (median of the daemon's stats.elapsed_ms; NA if absent)");
  sub->add_option("--svg", cfg->svg, "write bar charts of throughput and latency per client count");
  sub->callback([cfg] { run(*cfg); });
}

}  // namespace lsp::planner
