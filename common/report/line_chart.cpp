#include "common/report/line_chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/report/svg_parts.hpp"

namespace lsp::report {
namespace {

constexpr double kChartWidth = 860, kChartPanel = 320, kChartLeft = 70, kChartRight = 170, kChartTop = 40, kChartBottom = 50;

void panel(const LineChart& c, double y0, std::ostream& o) {
  for (const LineSeries& s : c.series)
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("LineChart '" + c.title + "': series '" + s.name + "' has " + std::to_string(s.x.size()) + " x and " +
                                  std::to_string(s.y.size()) + " y values");
  const double inf = std::numeric_limits<double>::infinity();
  double xlo = inf, xhi = -inf, ylo = inf, yhi = -inf;
  auto usable = [&](double x, double y) { return std::isfinite(x) && std::isfinite(y) && (!c.log_x || x > 0); };
  for (const LineSeries& s : c.series)
    for (size_t i = 0; i < s.x.size(); ++i)
      if (usable(s.x[i], s.y[i])) {
        const double x = c.log_x ? std::log10(s.x[i]) : s.x[i];
        xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
      }
  if (!(xlo <= xhi)) xlo = 0, xhi = 1;
  if (c.log_x) xlo = std::floor(xlo), xhi = std::ceil(xhi);
  if (xhi <= xlo) xhi = xlo + 1;
  if (c.y_lo < c.y_hi) ylo = c.y_lo, yhi = c.y_hi;
  if (!(ylo <= yhi)) ylo = 0, yhi = 1;
  if (yhi <= ylo) yhi = ylo + 1;
  const double pw = kChartWidth - kChartLeft - kChartRight, ph = kChartPanel - kChartTop - kChartBottom, yb = y0 + kChartTop + ph;
  auto px = [&](double x) { return kChartLeft + pw * ((c.log_x ? std::log10(x) : x) - xlo) / (xhi - xlo); };
  auto py = [&](double y) { return yb - ph * (y - ylo) / (yhi - ylo); };
  o << "<text x=\"" << num(kChartWidth / 2) << "\" y=\"" << num(y0 + 22) << "\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">"
    << xml_escape(c.title) << "</text>\n";
  o << "<line x1=\"" << num(kChartLeft) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(kChartLeft + pw) << "\" y2=\"" << num(yb) << "\" stroke=\"#000\"/>\n";
  o << "<line x1=\"" << num(kChartLeft) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(kChartLeft) << "\" y2=\"" << num(yb - ph) << "\" stroke=\"#000\"/>\n";
  for (int k = 0; k <= 5; ++k) {
    const double y = ylo + (yhi - ylo) * k / 5.0;
    o << "<line x1=\"" << num(kChartLeft - 4) << "\" y1=\"" << num(py(y)) << "\" x2=\"" << num(kChartLeft + pw) << "\" y2=\"" << num(py(y))
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << num(kChartLeft - 7) << "\" y=\"" << num(py(y) + 4) << "\" text-anchor=\"end\" font-size=\"11\">"
      << label(y) << "</text>\n";
  }
  std::vector<double> xt;
  if (c.log_x)
    for (double e = xlo; e <= xhi + 1e-9; e += 1) xt.push_back(std::pow(10.0, e));
  else
    for (int k = 0; k <= 5; ++k) xt.push_back(xlo + (xhi - xlo) * k / 5.0);
  for (double x : xt)
    o << "<line x1=\"" << num(px(x)) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(px(x)) << "\" y2=\"" << num(yb + 4)
      << "\" stroke=\"#000\"/>\n<text x=\"" << num(px(x)) << "\" y=\"" << num(yb + 17) << "\" text-anchor=\"middle\" font-size=\"11\">"
      << label(x) << "</text>\n";
  o << "<text x=\"" << num(kChartLeft + pw / 2) << "\" y=\"" << num(yb + 38) << "\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(c.x_label)
    << (c.log_x ? " (log scale)" : "") << "</text>\n";
  o << "<text transform=\"translate(18," << num(yb - ph / 2) << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(c.y_label)
    << "</text>\n";
  std::map<std::string, size_t> slot;
  for (const LineSeries& s : c.series) slot.emplace(s.name, slot.size());
  for (const LineSeries& s : c.series) {
    std::string pts;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (usable(s.x[i], s.y[i])) pts += num(px(s.x[i])) + "," + num(py(std::clamp(s.y[i], ylo, yhi))) + " ";
    if (pts.empty()) continue;
    o << "<polyline points=\"" << pts << "\" fill=\"none\" stroke=\"" << colour(slot[s.name]) << "\" stroke-width=\"1.5\" stroke-opacity=\"0.8\"><title>"
      << xml_escape(s.name) << "</title></polyline>\n";
  }
  for (const auto& [name, k] : slot) {
    const double ly = y0 + kChartTop + 8 + 18 * k, lx = kChartWidth - kChartRight + 12;
    o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly - 4) << "\" x2=\"" << num(lx + 14) << "\" y2=\"" << num(ly - 4) << "\" stroke=\""
      << colour(k) << "\" stroke-width=\"2\"/>\n<text x=\"" << num(lx + 19) << "\" y=\"" << num(ly) << "\" font-size=\"12\">" << xml_escape(name)
      << "</text>\n";
  }
}

}  // namespace

void write_svg(const std::vector<LineChart>& charts, const std::filesystem::path& file) {
  std::ostringstream o;
  const double h = kChartPanel * std::max<size_t>(1, charts.size());
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(kChartWidth) << "\" height=\"" << num(h) << "\" viewBox=\"0 0 " << num(kChartWidth) << " "
    << num(h) << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  for (size_t i = 0; i < charts.size(); ++i) panel(charts[i], kChartPanel * i, o);
  o << "</svg>\n";
  write_text(file, o.str());
}

}  // namespace lsp::report
