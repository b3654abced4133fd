// lsp-bench: the report writers (CSV round trip, mean ± std, SVG), and every paper-table subcommand
// end to end on a tiny budget, parsing back the CSV it writes (documented columns, row count, finite
// values).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/temp_dir.hpp"
#include "trainer/bench/bench_report.hpp"

namespace fs = std::filesystem;
using namespace lsp::trainer::bench;

namespace {

using TempDir = lsp::test::TempDir;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Run {
  int code = -1;
  std::string out, err;
};

Run run_bench(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string(LSP_BENCH_BINARY) + " --log-level warn " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Every cell of `numeric` columns parses as a finite number; a cell in `optional` may also be "NA".
void check_numbers(const Table& t, const std::vector<std::string>& numeric, const std::vector<std::string>& optional = {}) {
  for (size_t c = 0; c < t.columns.size(); ++c) {
    const bool num = std::find(numeric.begin(), numeric.end(), t.columns[c]) != numeric.end();
    const bool opt = std::find(optional.begin(), optional.end(), t.columns[c]) != optional.end();
    if (!num && !opt) continue;
    for (const auto& row : t.rows) {
      INFO("column " << t.columns[c] << " cell '" << row[c] << "'");
      if (opt && row[c] == "NA") continue;
      size_t used = 0;
      double v = NAN;
      REQUIRE_NOTHROW(v = std::stod(row[c], &used));
      CHECK(used == row[c].size());
      CHECK(std::isfinite(v));
    }
  }
}

bool well_formed_svg(const fs::path& p) {
  const std::string s = slurp(p);
  return s.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0 && s.size() > 20 && s.substr(s.size() - 7) == "</svg>\n";
}

}  // namespace

TEST_CASE("mean_std is numpy's mean and population std, skipping NaN", "[bench]") {
  // {1, 2, 3, 4}: mean 2.5, population variance ((1.5^2 + 0.5^2) * 2) / 4 = 1.25.
  const MeanStd m = mean_std({1.0, 2.0, NAN, 3.0, 4.0});
  CHECK(m.n == 4);
  CHECK(m.mean == Approx(2.5).epsilon(1e-15));
  CHECK(m.std == Approx(std::sqrt(1.25)).epsilon(1e-15));
  CHECK(mean_std({NAN}).n == 0);
  CHECK(fixed(mean_std({NAN}), 2) == "NA");
  CHECK(fixed(MeanStd{0.0213, 0.0049, 3}, 2) == "0.02 ± 0.00");
  CHECK(median({5.0, NAN, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(std::isnan(median({})));
}

TEST_CASE("CSV written by write_csv reads back cell for cell, quoting commas, quotes and newlines", "[bench]") {
  TempDir dir;
  Table t;
  t.columns = {"name", "value", "note"};
  t.add_row({"a,b", "1.5", "say \"hi\""});
  t.add_row({"plain", "-2e-3", "two\nlines"});
  t.add_row({"", "NA", ""});
  REQUIRE_THROWS_WITH(t.add_row({"too", "few"}), "Table::add_row: 2 cells for 3 columns");
  const fs::path f = dir.path() / "t.csv";
  write_csv(t, f);
  const Table back = read_csv(f);
  CHECK(back.columns == t.columns);
  CHECK(back.rows == t.rows);
  REQUIRE_THROWS_WITH(read_csv(dir.path() / "missing.csv"), Catch::Contains("missing.csv"));
  std::ofstream(dir.path() / "bad.csv") << "a,b\n1,2,3\n";
  REQUIRE_THROWS_WITH(read_csv(dir.path() / "bad.csv"), Catch::Contains("line 2: 3 cells for 2 columns"));
}

TEST_CASE("write_svg writes a standalone SVG and refuses series of the wrong length", "[bench]") {
  TempDir dir;
  BarChart c{"t <&>", "y", {"npm", "ppm"}, {{"ours", {1.0, NAN}, {0.1, 0.0}}, {"paper", {0.5, 2.0}, {}}}, false};
  write_svg(c, dir.path() / "c.svg");
  CHECK(well_formed_svg(dir.path() / "c.svg"));
  CHECK(slurp(dir.path() / "c.svg").find("t &lt;&amp;&gt;") != std::string::npos);
  c.log_y = true;
  write_svg(std::vector<BarChart>{c, c}, dir.path() / "two.svg");
  CHECK(well_formed_svg(dir.path() / "two.svg"));
  c.series[1].values.pop_back();
  REQUIRE_THROWS_WITH(write_svg(c, dir.path() / "bad.svg"), "BarChart 't <&>': series 'paper' has 1 values for 2 groups");
}

#ifdef LSP_BENCH_BINARY
TEST_CASE("lsp-bench skills, optimizers, planners and daemon run end to end on a tiny budget", "[bench][slow]") {
  TempDir dir;
  const fs::path store = dir.path() / "store";


  {
    // Table I: two skills, one seed, the tiny budget, as a batch in a results folder.
    const Run r = run_bench("skills --budget tiny --seeds 1 --skills pivot pull --starts 16 --pairs 16 --curve-starts 4 --curve-pairs 4 "
                            "--checkpoints 2 --reference-horizon 40 --out " + (dir.path() / "table1").string() + " --csv " +
                                (dir.path() / "skills.csv").string() + " --svg " + (dir.path() / "skills.svg").string() + " --svg-dir " +
                                (dir.path() / "curves").string(),
                            dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("Table I — budget tiny") != std::string::npos);
    const Table t = read_csv(dir.path() / "skills.csv");
    CHECK(t.columns == std::vector<std::string>{"budget", "skill", "method", "seeds", "success_mean", "success_std", "success_min",
                                                "value_prediction_mean", "value_prediction_std", "value_prediction_min", "vp_reference_mean",
                                                "vp_reference_std", "vp_reference_min", "train_seconds_mean", "budget_seconds_mean",
                                                "transitions_mean", "paper_success", "paper_value_prediction", "paper_minutes"});
    CHECK(t.rows.size() == 6u);  // 2 skills x 3 methods (rows without results say seeds = 0)
    const bool rl = r.err.find("not built") == std::string::npos;
    for (const auto& row : t.rows) {
      INFO(row[1] << " " << row[2]);
      const bool ran = row[2] == "ttpi" || rl;
      CHECK(row[3] == (ran ? "1" : "0"));
      if (!ran) continue;
      check_numbers(Table{{"s", "v", "w"}, {{row[4], row[7], row[10]}}}, {"s", "v", "w"});
      CHECK(std::stod(row[4]) >= 0.0);
      CHECK(std::stod(row[4]) <= 1.0);
      CHECK(std::stod(row[10]) >= 0.0);
      CHECK(std::stod(row[10]) <= 1.0);
    }
    CHECK(well_formed_svg(dir.path() / "skills.svg"));
    CHECK(well_formed_svg(dir.path() / "curves" / "table1_tiny_pivot.svg"));
    CHECK(well_formed_svg(dir.path() / "curves" / "table1_tiny_pull.svg"));
  }
  {
    // Table II: one initialisation per domain with small optimiser budgets; trains the missing skills (tiny).
    const std::string options = R"('{"cem-md": {"population": 100, "max_iterations": 10}, "shooting": {"samples": 500, "batch": 250},)"
                                R"( "ttgo": {"nodes": 4, "rmax": 4, "max_sweeps": 2, "samples": 10, "refine_iterations": 2, "refine_population": 50}}')";
    const Run r = run_bench("optimizers --store " + store.string() + " --train-profile tiny --inits 1 --threads 1 --options " + options + " --csv " +
                                (dir.path() / "opt.csv").string() + " --svg " + (dir.path() / "opt.svg").string(),
                            dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("Table II") != std::string::npos);
    const Table t = read_csv(dir.path() / "opt.csv");
    CHECK(t.columns == std::vector<std::string>{"domain", "skeleton", "init", "seed", "optimizer", "error", "objective", "violation", "seconds",
                                                "approximation_seconds", "inference_seconds", "evaluations", "iterations"});
    CHECK(t.rows.size() == 9u);  // 3 domains x 1 initialisation x 3 optimisers
    check_numbers(t, {"init", "seed", "error", "objective", "violation", "seconds", "approximation_seconds", "inference_seconds", "evaluations",
                      "iterations"});
    CHECK(well_formed_svg(dir.path() / "opt.svg"));
  }
  {
    // Table III: one target per domain, small searches.
    const Run r = run_bench("planners --store " + store.string() + " --train-profile tiny --targets 1 --solutions 1 --max-iterations 10 --threads 1 --csv " +
                                (dir.path() / "plan.csv").string() + " --svg " + (dir.path() / "plan.svg").string(),
                            dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("Table III") != std::string::npos);
    const Table t = read_csv(dir.path() / "plan.csv");
    CHECK(t.columns == std::vector<std::string>{"domain", "target", "method", "symbolic_goal", "solved", "first_solution_s", "elapsed_s",
                                                "solutions", "best_skeleton", "sequence_length", "cumulative_reward", "final_error", "status",
                                                "skeletons"});
    CHECK(t.rows.size() == 9u);  // 3 domains x 1 target x (lsp, lsp_goal, stap)
    check_numbers(t, {"target", "symbolic_goal", "solved", "elapsed_s", "solutions"}, {"first_solution_s", "sequence_length", "cumulative_reward", "final_error"});
    for (const auto& row : t.rows) {
      INFO(row[0] << " " << row[2]);
      // Solved rows have every quality number; the normalised cumulative reward is at most the length.
      if (row[4] == "1") {
        CHECK(row[5] != "NA");
        CHECK(std::stod(row[10]) >= 0.0);
        CHECK(std::stod(row[10]) <= std::stod(row[9]));
      } else {
        CHECK(row[5] == "NA");
      }
    }
    CHECK(well_formed_svg(dir.path() / "plan.svg"));
  }
#ifdef LSP_BENCH_HAS_DAEMON_TEST
  {
    // The daemon on a temporary socket with the tiny store, 1 and 2 clients, 2 requests each.
    const Run r = run_bench("daemon --store " + store.string() + " --clients 1 2 --requests 2 --max-iterations 10 --threads 1 --csv " +
                                (dir.path() / "daemon.csv").string() + " --svg " + (dir.path() / "daemon.svg").string(),
                            dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("exit code after SIGTERM: 0 (clean)") != std::string::npos);
    const Table t = read_csv(dir.path() / "daemon.csv");
    const std::vector<std::string> numeric{"clients", "requests", "failed", "unsolved", "elapsed_s", "throughput_per_s", "p50_ms", "p90_ms", "p99_ms",
                                           "server_p50_ms"};
    std::vector<std::string> columns{"converge"};
    columns.insert(columns.end(), numeric.begin(), numeric.end());
    CHECK(t.columns == columns);
    // Both request modes (converged plans, then "converge": false), each with 1 and 2 clients.
    REQUIRE(t.rows.size() == 4u);
    check_numbers(t, numeric);
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK(t.rows[i][0] == (i < 2 ? "true" : "false"));
      CHECK(t.rows[i][2] == (i % 2 == 0 ? "2" : "4"));
      CHECK(t.rows[i][3] == "0");
    }
    CHECK(well_formed_svg(dir.path() / "daemon.svg"));
  }
#endif
}
#endif
