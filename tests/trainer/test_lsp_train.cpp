// lsp-train's bad-input errors: exit code 2 and one line naming the flag and the allowed range.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/temp_dir.hpp"

namespace {

struct Run {
  int code = -1;
  std::string err;
};

Run run(const std::string& args, const std::filesystem::path& dir) {
  const auto err_file = dir / "stderr.txt";
  const std::string cmd = std::string(LSP_TRAIN_BINARY) + " " + args + " >/dev/null 2>" + err_file.string();
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(err_file);
  std::stringstream s;
  s << f.rdbuf();
  r.err = s.str();
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("lsp-train exits 2 with a one-line message on bad input", "[lsp-train]") {
  const lsp::test::TempDir dir("cli");
  const std::string store = " --store " + (dir.path() / "store").string();
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"train shove" + store, "unknown skill 'shove'; allowed: push, pivot, pull, pick, place, all"},
      {"train push --eps 0" + store, "--eps: 0 is outside (0, inf)"},
      {"train push --eps -1" + store, "--eps: -1 is outside (0, inf)"},
      {"train push --rmax 0" + store, "--rmax: 0 is outside [1, 2147483647]"},
      {"train push --nodes 1" + store, "--nodes: 1 is outside [2, 100000]"},
      {"train push --profile fast" + store, "--profile"},
      {"train push --threads -3" + store, "--threads = -3"},
      {"eval shove" + store, "unknown skill 'shove'"},
      {"eval push --format xml" + store, "--format = 'xml'"},
      {"train push --eps abc" + store, "--eps"},
      {"train push --final-steps 0" + store, "--final-steps: 0 is outside [1, 10000]"},
      {"evaluate push --backups 0" + store, "--backups: 0 is outside [1, 100000]"},
      {"evaluate push --steps 0" + store, "--steps: 0 is outside [1, 10000]"},
      {"evaluate push --tolerance 1" + store, "--tolerance: 1 is outside (0, 1)"},
      {"evaluate shove" + store, "unknown skill 'shove'"},
      {"eval pivot --trace t.csv" + store, "--trace is used with --physics only"},
      {"eval pivot --physics --starts 0" + store, "--starts = 0"},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const Run r = run(c.args, dir.path());
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(c.expect) != std::string::npos);
  }
}

TEST_CASE("lsp-train refuses an unwritable store before training", "[lsp-train]") {
  const lsp::test::TempDir dir("cli-store");
  // A path below a regular file can be neither created nor written (whatever the user's privileges).
  std::ofstream(dir.path() / "file") << "x";
  const Run r = run("train pivot --profile tiny --store " + (dir.path() / "file" / "store").string(), dir.path());
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(r.err.find("--store") != std::string::npos);
  // A missing store for eval is also caller input.
  const Run e = run("eval pivot --store " + (dir.path() / "nowhere").string(), dir.path());
  CHECK(e.code == 2);
  CHECK(e.err.find("--store") != std::string::npos);
}

TEST_CASE("lsp-train trains, evaluates, lists and shows a tiny pivot model", "[lsp-train][slow]") {
  const lsp::test::TempDir dir("cli-run");
  const std::string store = " --store " + (dir.path() / "store").string();
  REQUIRE(run("train pivot --profile tiny --seed 3" + store, dir.path()).code == 0);
  const auto out = dir.path() / "eval.json";
  const std::string cmd = std::string(LSP_TRAIN_BINARY) + " eval pivot --starts 50 --pairs 50 --format json" + store + " >" + out.string() + " 2>/dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream f(out);
  std::string json((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"skill\":\"pivot\"", "\"success_rate\"", "\"value_prediction\"", "\"starts\":50", "\"pairs\":50", "\"train_seconds\""}) {
    INFO(json);
    CHECK(json.find(key) != std::string::npos);
  }
  // The same policy alone in MuJoCo, in the first domain running pivot (NPM, with its wall).
  const auto phys = dir.path() / "physics.json";
  const auto pfail = dir.path() / "physics-failures.csv", ptrace = dir.path() / "physics-trace.csv";
  const std::string pcmd = std::string(LSP_TRAIN_BINARY) + " eval pivot --physics --starts 3 --format json --domains " LSP_DOMAINS_DIR + store +
                           " --failures " + pfail.string() + " --trace " + ptrace.string() + " >" + phys.string() + " 2>/dev/null";
  REQUIRE(std::system(pcmd.c_str()) == 0);
  // The failure table and the trajectories have their headers whether or not a start failed.
  std::string header;
  std::getline(std::ifstream(pfail) >> std::ws, header);
  CHECK(header.rfind("start,start_beta,", 0) == 0);
  CHECK(header.find(",end,") != std::string::npos);
  CHECK(header.find(",contacts") != std::string::npos);
  std::getline(std::ifstream(ptrace) >> std::ws, header);
  CHECK(header.rfind("start,t,object_x,", 0) == 0);
  std::ifstream pf(phys);
  const std::string pj((std::istreambuf_iterator<char>(pf)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"domain\":\"npm\"", "\"staged\":3", "\"physics_success\"", "\"analytic_success\"", "\"ends\""}) {
    INFO(pj);
    CHECK(pj.find(key) != std::string::npos);
  }
  const Run nowhere = run("eval pivot --physics --domain nowhere --domains " LSP_DOMAINS_DIR + store, dir.path());
  CHECK(nowhere.code == 2);
  CHECK(nowhere.err.find("--domain") != std::string::npos);
  CHECK(run("info pivot" + store, dir.path()).code == 0);
  CHECK(run("list" + store, dir.path()).code == 0);
  // A new evaluation of the stored policy rewrites the model, saying so in its metadata.
  REQUIRE(run("evaluate pivot --steps 8 --tolerance 1e-3" + store, dir.path()).code == 0);
  const auto info = dir.path() / "info.json";
  REQUIRE(std::system((std::string(LSP_TRAIN_BINARY) + " info pivot" + store + " >" + info.string() + " 2>/dev/null").c_str()) == 0);
  std::ifstream g(info);
  const std::string meta((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
  INFO(meta);
  CHECK(meta.find("\"by\": \"lsp-train evaluate\"") != std::string::npos);
  CHECK(meta.find("\"steps\": 8") != std::string::npos);
}
