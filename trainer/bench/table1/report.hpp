#pragma once
// The Table I report of a batch's results folder: per budget a markdown table (mean ± std and min
// over seeds, next to the paper's cells), the value prediction against the reference returns, the
// merged learning curves (CSV) and one SVG of curves per budget and skill.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "trainer/bench/table1/batch_jobs.hpp"

namespace lsp::trainer::table1 {

struct ReportFiles {
  /// Summary rows (one per budget, skill, method); empty: not written.
  std::filesystem::path csv;
  /// Bar charts of the first budget, ours next to the paper's; empty: not written.
  std::filesystem::path svg;
  /// table1_<budget>_<skill>.svg learning curves; empty: not written.
  std::filesystem::path svg_dir;
};

/// Reads DIR/results.csv and the job folders; prints the tables to `out`; writes
/// DIR/rows_with_reference.csv (every row plus its value prediction against the reference returns),
/// DIR/curves.csv and the files asked for. Rows missing from an unfinished batch are left out and
/// the row count per cell says so.
void report(const BatchRequest& request, const std::filesystem::path& dir, const ReportFiles& files, std::ostream& out);

}  // namespace lsp::trainer::table1
