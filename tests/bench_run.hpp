#pragma once
// Running a benchmark program in a test: its exit code and output, and checks of the CSV and SVG it
// writes (finite numbers in numeric columns, a standalone SVG document).

#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/report/bench_report.hpp"

namespace lsp::test {

namespace fs = std::filesystem;
using report::Table;

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Run {
  int code = -1;
  std::string out, err;
};

// Runs `binary --log-level warn ARGS` with stdout and stderr in files under dir.
inline Run run_bench(const std::string& binary, const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = binary + " --log-level warn " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Every cell of `numeric` columns parses as a finite number; a cell in `optional` may also be "NA".
inline void check_numbers(const Table& t, const std::vector<std::string>& numeric, const std::vector<std::string>& optional = {}) {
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

inline bool well_formed_svg(const fs::path& p) {
  const std::string s = slurp(p);
  return s.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0 && s.size() > 20 && s.substr(s.size() - 7) == "</svg>\n";
}

}  // namespace lsp::test
