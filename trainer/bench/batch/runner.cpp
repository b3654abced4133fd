#include "trainer/bench/batch/runner.hpp"

#include <algorithm>
#include <cctype>
#include <functional>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "trainer/bench/batch/pool.hpp"

namespace lsp::trainer::batch {
namespace {

std::map<std::string, Executor>& executors() {
  static std::map<std::string, Executor> e;
  return e;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string hms(double s) {
  if (!(s >= 0.0)) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

nlohmann::json read_json(const std::filesystem::path& f) {
  std::ifstream in(f);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

void check_id(const std::string& id) {
  const bool ok = !id.empty() && id != "." && id != ".." &&
                  std::all_of(id.begin(), id.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'; });
  if (!ok) throw std::invalid_argument("batch: job id '" + id + "' must be letters, digits, '-', '_' or '.'");
}

// Every job's dependencies exist and none depends on itself through others.
void check_graph(const std::vector<Job>& jobs) {
  std::map<std::string, const Job*> by_id;
  for (const Job& j : jobs) {
    check_id(j.id);
    if (!by_id.emplace(j.id, &j).second) throw std::invalid_argument("batch: job id '" + j.id + "' appears twice");
  }
  for (const Job& j : jobs)
    for (const auto& d : j.after)
      if (!by_id.count(d)) throw std::invalid_argument("batch: job '" + j.id + "' waits for '" + d + "', which is not in the batch");
  std::map<std::string, int> state;  // 1 on the stack, 2 done
  std::function<void(const Job&)> visit = [&](const Job& j) {
    state[j.id] = 1;
    for (const auto& d : j.after) {
      if (state[d] == 1) throw std::invalid_argument("batch: jobs '" + j.id + "' and '" + d + "' wait for each other");
      if (state[d] == 0) visit(*by_id[d]);
    }
    state[j.id] = 2;
  };
  for (const Job& j : jobs)
    if (state[j.id] == 0) visit(j);
}

}  // namespace

void register_executor(const std::string& name, Executor executor) { executors()[name] = std::move(executor); }

Row run_executor(const std::string& name, const nlohmann::json& spec, const std::filesystem::path& job_dir, const std::filesystem::path& results_dir) {
  const auto it = executors().find(name);
  if (it == executors().end()) {
    std::string names;
    for (const auto& [n, e] : executors()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("batch: unknown executor '" + name + "'; registered: " + names);
  }
  return it->second(spec, job_dir, results_dir);
}

namespace detail {

void write_result(const Ticket& t, const Row& row) {
  const std::filesystem::path dir = t.at("dir").get<std::string>();
  const std::filesystem::path tmp = dir / "result.json.tmp", out = dir / "result.json";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << nlohmann::json{{"id", t.at("id")}, {"spec", t.at("spec")}, {"row", row}}.dump(1) << "\n";
    f.flush();
    if (!f) throw std::runtime_error("batch: cannot write '" + tmp.string() + "'");
  }
  std::filesystem::rename(tmp, out);
}

Finished run_ticket(const Ticket& t) {
  Finished f;
  f.id = t.at("id").get<std::string>();
  try {
    const std::filesystem::path dir = t.at("dir").get<std::string>();
    f.row = run_executor(t.at("executor").get<std::string>(), t.at("spec"), dir, t.at("results_dir").get<std::string>());
    f.row["id"] = f.id;
    write_result(t, f.row);
    f.ok = true;
  } catch (const std::exception& e) {
    f.error = e.what();
  }
  return f;
}

}  // namespace detail

int run_worker_main(const std::filesystem::path& job_file) {
  const nlohmann::json t = read_json(job_file);
  if (t.is_null()) {
    spdlog::error("batch worker: cannot read the job file '{}'", job_file.string());
    return 1;
  }
  const detail::Finished f = detail::run_ticket(t);
  if (!f.ok) {
    spdlog::error("batch job {} failed: {}", f.id, f.error);
    return 1;
  }
  return 0;
}

BatchSummary run_batch(const BatchConfig& cfg, std::vector<Job> jobs) {
  check_graph(jobs);
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(cfg.dir / "jobs");
  ResultsFile results(cfg.dir / "results.csv", cfg.columns);
  BatchSummary sum;
  sum.total = static_cast<int>(jobs.size());

  auto dir_of = [&](const Job& j) { return cfg.dir / "jobs" / j.id; };
  auto ticket_of = [&](const Job& j) {
    return detail::Ticket{{"id", j.id}, {"executor", j.executor}, {"spec", j.spec}, {"dir", dir_of(j).string()}, {"results_dir", cfg.dir.string()}};
  };
  auto deps_of = [&](const Job& j) {
    std::vector<const Row*> d;
    for (const auto& id : j.after) d.push_back(results.find(id));
    return d;
  };

  std::vector<Job*> pending;
  for (Job& j : jobs) {
    if (results.find(j.id)) {
      ++sum.skipped;
      continue;
    }
    pending.push_back(&j);
  }
  if (sum.skipped > 0) spdlog::info("batch: {} of {} jobs already in '{}', skipped", sum.skipped, sum.total, results.path().string());

  std::unique_ptr<detail::Pool> pool =
      under_mpi() ? detail::make_mpi_pool() : detail::make_local_pool(cfg.jobs, cfg.program, cfg.worker_args);
  std::map<std::string, Job*> in_flight;
  std::map<std::string, std::chrono::steady_clock::time_point> started;
  std::set<std::string> failed;
  std::vector<double> durations;

  // Expected durations are on the jobs' own clock (a budget); the ratio of wall time to expected
  // time of the finished jobs converts them (a loaded machine stretches every job alike).
  double expected_done = 0.0, wall_done = 0.0;
  auto eta = [&]() {
    double mean = 0.0;
    for (double d : durations) mean += d;
    mean = durations.empty() ? 0.0 : mean / static_cast<double>(durations.size());
    const double stretch = expected_done > 0.0 ? wall_done / expected_done : 1.0;
    auto guess = [&](const Job* j) { return j->expected_seconds > 0.0 ? stretch * j->expected_seconds : mean; };
    double left = 0.0;
    for (const Job* j : pending) left += guess(j);
    for (const auto& [id, j] : in_flight) left += std::max(0.0, guess(j) - since(started[id]));
    return durations.empty() && left == 0.0 ? -1.0 : left / std::max(1, pool->slots());
  };

  auto record = [&](const Job& j, const Row& row, double seconds, const char* how) {
    Row r = row;
    r["id"] = j.id;
    results.append(r);
    ++sum.finished;
    durations.push_back(seconds);
    if (j.expected_seconds > 0.0 && seconds > 0.0) expected_done += j.expected_seconds, wall_done += seconds;
    // Jobs whose dependencies are now all finished learn their budget (and expected time) now.
    if (cfg.prepare)
      for (Job* p : pending) {
        bool ready = true;
        for (const auto& d : p->after) ready = ready && results.find(d) != nullptr;
        if (ready) cfg.prepare(*p, deps_of(*p));
      }
    const int done = sum.skipped + sum.finished;
    spdlog::info("[{}/{}] {} {} in {:.1f} s; elapsed {}, ETA {}", done, sum.total, j.label.empty() ? j.id : j.label, how, seconds, hms(since(t0)),
                 hms(eta()));
  };

  while (!pending.empty() || !in_flight.empty()) {
    // Start every ready job while there is a free slot (list order first).
    for (auto it = pending.begin(); it != pending.end() && static_cast<int>(in_flight.size()) < pool->slots();) {
      Job& j = **it;
      bool ready = true, blocked = false;
      for (const auto& d : j.after) {
        if (failed.count(d)) blocked = true;
        if (!results.find(d)) ready = false;
      }
      if (blocked) {
        spdlog::error("batch: job {} not run: a job it waits for failed", j.id);
        failed.insert(j.id);
        ++sum.failed;
        it = pending.erase(it);
        continue;
      }
      if (!ready) {
        ++it;
        continue;
      }
      if (cfg.prepare) cfg.prepare(j, deps_of(j));
      const std::filesystem::path dir = dir_of(j);
      std::filesystem::create_directories(dir);
      // A complete result of an earlier run that was killed before recording it: keep it.
      const nlohmann::json prev = read_json(dir / "result.json");
      if (!prev.is_null() && prev.value("id", "") == j.id && prev.value("spec", nlohmann::json()) == j.spec && prev.contains("row")) {
        record(j, prev["row"].get<Row>(), 0.0, "recovered from an interrupted run");
        it = pending.erase(it);
        continue;
      }
      std::filesystem::remove(dir / "result.json");
      {
        std::ofstream attempts(dir / "attempts.log", std::ios::app);
        attempts << std::time(nullptr) << "\n";
      }
      const detail::Ticket t = ticket_of(j);
      {
        std::ofstream f(dir / "job.json", std::ios::trunc);
        f << t.dump(1) << "\n";
      }
      pool->start(t);
      in_flight[j.id] = &j;
      started[j.id] = std::chrono::steady_clock::now();
      it = pending.erase(it);
    }
    if (in_flight.empty()) {
      if (!pending.empty()) throw std::logic_error("batch: jobs left that can never start");
      break;
    }
    const detail::Finished f = pool->wait();
    const auto it = in_flight.find(f.id);
    if (it == in_flight.end()) throw std::logic_error("batch: a worker reported job '" + f.id + "', which is not running");
    Job& j = *it->second;
    const double secs = since(started[f.id]);
    in_flight.erase(it);
    if (f.ok) {
      record(j, f.row, secs, "done");
    } else {
      failed.insert(j.id);
      ++sum.failed;
      spdlog::error("batch: job {} failed after {:.1f} s: {}", j.id, secs, f.error);
    }
  }
  sum.seconds = since(t0);
  spdlog::info("batch: {} jobs finished in this run, {} skipped, {} failed; {} in '{}'", sum.finished, sum.skipped, sum.failed, hms(sum.seconds),
               cfg.dir.string());
  return sum;
}

}  // namespace lsp::trainer::batch
