// lsp-plan-bench: every planning subcommand (execution in MuJoCo included) end to end on a tiny budget (the missing skills trained
// by lsp-train with the tiny profile), parsing back the CSV it writes (documented columns, row count,
// finite values).
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "common/report/bench_report.hpp"
#include "tests/bench_run.hpp"
#include "tests/temp_dir.hpp"

namespace fs = std::filesystem;
using lsp::report::Table;
using lsp::report::read_csv;
using lsp::test::check_numbers;
using lsp::test::Run;
using lsp::test::well_formed_svg;

namespace {

Run run_bench(const std::string& args, const fs::path& dir) { return lsp::test::run_bench(LSP_PLAN_BENCH_BINARY, args, dir); }

}  // namespace

TEST_CASE("lsp-plan-bench optimizers, planners and daemon run end to end on a tiny budget", "[bench][slow]") {
  lsp::test::TempDir dir;
  const fs::path store = dir.path() / "store";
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
                                                "solutions", "best_skeleton", "sequence_length", "cumulative_reward", "value_term", "final_error",
                                                "status", "skeletons"});
    CHECK(t.rows.size() == 9u);  // 3 domains x 1 target x (lsp, lsp_goal, stap)
    check_numbers(t, {"target", "symbolic_goal", "solved", "elapsed_s", "solutions"}, {"first_solution_s", "sequence_length", "cumulative_reward", "value_term", "final_error"});
    for (const auto& row : t.rows) {
      INFO(row[0] << " " << row[2]);
      // Solved rows have every quality number; the normalised cumulative reward is at most the length.
      if (row[4] == "1") {
        CHECK(row[5] != "NA");
        CHECK(row[11] != "NA");
        CHECK(std::stod(row[10]) >= 0.0);
        CHECK(std::stod(row[10]) <= std::stod(row[9]));
      } else {
        CHECK(row[5] == "NA");
      }
    }
    CHECK(well_formed_svg(dir.path() / "plan.svg"));
  }
  {
    // Execution in MuJoCo: one PM target, two conditions, short segments; a second run resumes from the
    // rows and executes nothing new.
    const std::string args = "execute --store " + store.string() + " --domain pm --targets 1 --condition nominal --condition disturbance " +
                             "--max-iterations 10 --horizon 2 --format csv --rows-dir " + (dir.path() / "rows").string();
    const Run r = run_bench(args, dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    const Table rows = read_csv(dir.path() / "rows" / "pm.csv");
    CHECK(rows.columns == std::vector<std::string>{"domain", "target", "condition", "replanning", "planned", "success", "final_error", "replans",
                                                   "sim_s", "wall_ms", "cpu_ms", "failure", "skeleton"});
    CHECK(rows.rows.size() == 4u);  // 1 target x 2 conditions x replanning off, on
    const Run again = run_bench(args, dir.path());
    REQUIRE(again.code == 0);
    CHECK(again.out == r.out);
    CHECK(read_csv(dir.path() / "rows" / "pm.csv").rows.size() == 4u);
    const Table summary = lsp::report::parse_csv(r.out, "stdout");
    CHECK(summary.columns == std::vector<std::string>{"domain", "condition", "replanning", "targets", "executed_success", "final_error_median",
                                                      "replans_mean", "sim_s_per_plan", "wall_ms_per_plan", "cpu_ms_per_plan"});
    CHECK(summary.rows.size() == 4u);
  }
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
}
