// The report writers (CSV round trip, mean ± std, SVG), and `lsp-bench skills` end to end on a tiny
// budget, parsing back the CSV it writes (documented columns, row count, finite values).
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
#include "common/report/bench_report.hpp"
#include "tests/bench_run.hpp"

namespace fs = std::filesystem;
using namespace lsp::report;

namespace {

using TempDir = lsp::test::TempDir;
using lsp::test::check_numbers;
using lsp::test::Run;
using lsp::test::slurp;
using lsp::test::well_formed_svg;

Run run_bench(const std::string& args, const fs::path& dir) { return lsp::test::run_bench(LSP_BENCH_BINARY, args, dir); }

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

TEST_CASE("lsp-bench skills runs end to end on a tiny budget", "[bench][slow]") {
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
    // Stored V against the exact lattice DP (pivot, pull: the tiny models Table I trained, one per job folder).
    fs::create_directories(store);
    for (const std::string skill : {"pivot", "pull"})
      fs::copy_file(dir.path() / "table1" / "jobs" / ("ttpi-tiny-" + skill + "-ttpi-s1") / (skill + ".h5"), store / (skill + ".h5"));
    const Run r = run_bench("values --store " + store.string() + " --skills pivot pull --states 40 --csv " + (dir.path() / "values.csv").string(),
                            dir.path());
    INFO(r.err);
    REQUIRE(r.code == 0);
    const Table t = read_csv(dir.path() / "values.csv");
    CHECK(t.columns == std::vector<std::string>{"skill", "reference", "states", "corr", "mean_abs_err_frac", "max_abs_err_frac", "slope",
                                                "vp_vs_reference", "success_policy", "success_reference", "category_order", "category_best",
                                                "seconds"});
    REQUIRE(t.rows.size() == 2u);
    check_numbers(t, {"states", "corr", "mean_abs_err_frac", "max_abs_err_frac", "slope", "vp_vs_reference", "success_policy", "success_reference",
                      "seconds"});
    for (const auto& row : t.rows) {
      INFO(row[0] << ": " << row[1]);
      CHECK(row[1].rfind("lattice DP", 0) == 0);
      CHECK(row[2] == "40");
      // Errors are fractions of the reference's range; V and the DP value are both discounted returns
      // in reward units, so they correlate positively.
      CHECK(std::stod(row[4]) >= 0.0);
      CHECK(std::stod(row[4]) <= std::stod(row[5]));
      CHECK(std::stod(row[3]) > 0.0);
      // Neither state has a categorical axis to order.
      CHECK(row[10] == "NA");
      CHECK(row[11] == "NA");
    }
  }
}
