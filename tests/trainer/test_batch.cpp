// The batch runner: the append-only results file (rows survive reopening, a torn last line is
// dropped, a foreign header is refused), and `lsp-bench skills` on tiny budgets killed with SIGKILL
// mid-batch, then run again: every job ends with exactly one row, and no job that had its row
// before the kill ran again (at most the one job in flight is lost).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/temp_dir.hpp"
#include "trainer/bench/batch/results_file.hpp"
#include "common/report/bench_report.hpp"

namespace fs = std::filesystem;
using lsp::test::TempDir;
using lsp::trainer::batch::ResultsFile;
using lsp::trainer::batch::Row;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Rows of a results file as the runner left it (the file must parse).
std::vector<std::string> ids(const fs::path& results) {
  std::vector<std::string> out;
  if (!fs::exists(results)) return out;
  const std::string text = slurp(results);
  // Polled while the runner writes it: only complete lines count, and a file whose header line is
  // not complete yet (just created) has no rows.
  const auto cut = text.rfind('\n');
  if (cut == std::string::npos) return out;
  const auto t = lsp::report::parse_csv(text.substr(0, cut + 1), results.string());
  for (const auto& r : t.rows) out.push_back(r[0]);
  return out;
}

int attempts(const fs::path& job_dir) {
  std::ifstream f(job_dir / "attempts.log");
  int n = 0;
  for (std::string line; std::getline(f, line);) n += !line.empty();
  return n;
}

std::vector<std::string> batch_args(const fs::path& out) {
  return {LSP_BENCH_BINARY, "--log-level", "warn", "skills", "--budget", "tiny", "--seeds", "2", "--skills", "pivot", "--starts", "8",
          "--pairs", "8", "--curve-starts", "4", "--curve-pairs", "4", "--checkpoints", "2", "--reference-horizon", "40", "--out", out.string()};
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("ResultsFile appends rows that a reopen reads back, and drops a torn last line", "[batch]") {
  TempDir dir;
  const fs::path f = dir / "results.csv";
  {
    ResultsFile r(f, {"id", "a", "b"});
    r.append({{"id", "j1"}, {"a", "1"}, {"b", "x,y"}});
    r.append({{"id", "j2"}, {"a", "2"}});
    CHECK_THROWS_WITH(r.append({{"id", "j1"}}), Catch::Contains("already recorded"));
    CHECK_THROWS_WITH(r.append({{"id", "j3"}, {"c", "1"}}), Catch::Contains("unknown column 'c'"));
  }
  {
    std::ofstream app(f, std::ios::app);
    app << "j3,3";  // a writer killed in the middle of a row: no newline
  }
  ResultsFile r(f, {"id", "a", "b"});
  REQUIRE(r.rows().size() == 2);
  CHECK(r.find("j1")->at("b") == "x,y");
  CHECK(r.find("j2")->at("b").empty());
  CHECK(r.find("j3") == nullptr);
  r.append({{"id", "j3"}, {"a", "3"}});
  CHECK(ResultsFile(f, {"id", "a", "b"}).rows().size() == 3);
  CHECK_THROWS_WITH(ResultsFile(f, {"id", "other"}), Catch::Contains("use another results folder"));
  // A file without a complete header line (a writer killed as it created it) holds nothing: it is
  // started again, not refused.
  const fs::path torn = dir / "torn.csv";
  std::ofstream(torn) << "id,a";
  {
    ResultsFile t(torn, {"id", "a", "b"});
    CHECK(t.rows().empty());
    t.append({{"id", "j1"}, {"a", "1"}});
  }
  CHECK(ResultsFile(torn, {"id", "a", "b"}).rows().size() == 1);
  CHECK(slurp(torn).rfind("id,a,b\n", 0) == 0);
  const fs::path other = dir / "other.csv";
  std::ofstream(other) << "not a header";
  CHECK_THROWS_WITH(ResultsFile(other, {"id", "a", "b"}), Catch::Contains("not a results file"));
  CHECK(slurp(other) == "not a header");
}

TEST_CASE("lsp-bench skills: a batch killed with SIGKILL continues without redoing finished jobs", "[batch][slow]") {
  TempDir dir;
  const fs::path out = dir / "batch";
  const fs::path results = out / "results.csv";
  // Start the batch and kill it as soon as a row exists: the runner is then between two jobs or
  // inside one. Whatever the moment, the assertions below hold.
  const pid_t pid = spawn(batch_args(out), dir / "first.log");
  bool exited = false;
  while (!exited && ids(results).empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    int status = 0;
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    wait_exit(pid);
  }
  const std::vector<std::string> before = ids(results);
  INFO(slurp(dir / "first.log"));
  REQUIRE(!before.empty());

  const pid_t again = spawn(batch_args(out), dir / "second.log");
  const int code = wait_exit(again);
  INFO(slurp(dir / "second.log"));
  REQUIRE(code == 0);
  const std::vector<std::string> after = ids(results);
  const std::set<std::string> unique(after.begin(), after.end());
  CHECK(unique.size() == after.size());  // one row per job
  // Rows of the first run stay first and in order.
  REQUIRE(after.size() >= before.size());
  for (std::size_t i = 0; i < before.size(); ++i) CHECK(after[i] == before[i]);
  // pivot, 2 seeds: TTPI x 2, the reference, and (with libtorch) SAC x 2 and PPO x 2.
  const bool rl = unique.count("tiny-pivot-sac-s1") > 0;
  CHECK(after.size() == (rl ? 7u : 3u));
  int started = 0;
  for (const auto& id : after) {
    INFO(id);
    const int n = attempts(out / "jobs" / id);
    started += n;
    // A job recorded before the kill never starts again.
    if (std::find(before.begin(), before.end(), id) != before.end()) CHECK(n == 1);
  }
  CHECK(started <= static_cast<int>(after.size()) + 1);  // --jobs 1: at most the job in flight ran twice
  // Every job left its files: a model, the learning curve and V at the evaluation pairs.
  const auto t = lsp::report::read_csv(results);
  for (const auto& r : t.rows) {
    INFO(r[0]);
    CHECK(fs::exists(out / "jobs" / r[0] / "pair_values.csv"));
  }
  // Re-running a finished batch runs nothing and prints the tables.
  const pid_t third = spawn(batch_args(out), dir / "third.log");
  REQUIRE(wait_exit(third) == 0);
  CHECK(ids(results) == after);
  const std::string report = slurp(dir / "third.log");
  CHECK(report.find("Table I — budget tiny") != std::string::npos);
  CHECK(fs::exists(out / "curves.csv"));
  CHECK(fs::exists(out / "rows_with_reference.csv"));
}
