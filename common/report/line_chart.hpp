#pragma once
// Line charts as plain SVG (learning curves: a quantity against time), several panels per file.

#include <filesystem>
#include <string>
#include <vector>

namespace lsp::report {

struct LineSeries {
  /// Legend entry; series with the same name share one legend line and colour.
  std::string name;
  std::vector<double> x, y;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  /// Logarithmic x axis (times spanning decades); points with x <= 0 are left out.
  bool log_x = false;
  /// Fixed y range when lo < hi (e.g. [0, 1] for rates); else the data's.
  double y_lo = 0.0, y_hi = 0.0;
};

/// Panels stacked vertically in one standalone SVG. Throws std::invalid_argument when a series' x and
/// y differ in length, std::runtime_error naming the file when it cannot be written.
void write_svg(const std::vector<LineChart>& charts, const std::filesystem::path& file);

}  // namespace lsp::report
