#pragma once
// What the lsp-bench subcommands write: tables (markdown on stdout, CSV files of raw rows), mean ± std
// summaries, and grouped bar charts as plain hand-written SVG (no plotting dependency).

#include <filesystem>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace lsp::report {

/// A cell not measured: statistics skip it, tables print "NA", charts draw nothing.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Mean and population standard deviation (numpy's default, as the paper's "± std"); NaN entries
/// are skipped, n counts the others; both NaN when n == 0.
struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
  int n = 0;
};
MeanStd mean_std(const std::vector<double>& values);
/// Median of the finite entries (NaN when none).
double median(std::vector<double> values);

/// "0.021" with `decimals` digits; "NA" for NaN.
std::string fixed(double v, int decimals);
/// "0.02 ± 0.01"; "NA" when n == 0.
std::string fixed(const MeanStd& m, int decimals);

/// Rows of text cells under named columns.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;

  /// Throws std::invalid_argument when the row's size differs from the number of columns.
  void add_row(std::vector<std::string> row);
};

/// A GitHub-flavoured markdown table ('|' in cells escaped).
void print_markdown(const Table& table, std::ostream& out);
/// CSV (RFC 4180: cells with a comma, quote or newline are quoted), header line first. Writes to a
/// temporary file next to `file` and renames it. Throws std::runtime_error naming the file.
void write_csv(const Table& table, const std::filesystem::path& file);
/// Reads a CSV file that write_csv wrote (header row first). Throws std::runtime_error naming the file.
Table read_csv(const std::filesystem::path& file);
/// One CSV line of cells (quoted as write_csv does), with its newline.
std::string csv_line(const std::vector<std::string>& cells);
/// Parses CSV text as read_csv does; `name` (a file name) goes into the error messages.
Table parse_csv(const std::string& text, const std::string& name);

/// One series of a grouped bar chart: a value (and optional error bar, same length or empty) per group.
struct BarSeries {
  std::string name;
  std::vector<double> values;
  std::vector<double> errors;
};

/// Groups along x, one bar per series in each group; NaN values draw no bar and print "NA".
struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;
  std::vector<BarSeries> series;
  /// Logarithmic y axis (for times spanning decades); values <= 0 draw no bar.
  bool log_y = false;
};

/// Writes the chart as a standalone SVG file. Throws std::runtime_error naming the file; throws
/// std::invalid_argument when a series' length differs from the number of groups.
void write_svg(const BarChart& chart, const std::filesystem::path& file);

/// Several charts stacked vertically in one SVG file (one panel per chart).
void write_svg(const std::vector<BarChart>& charts, const std::filesystem::path& file);

}  // namespace lsp::report
