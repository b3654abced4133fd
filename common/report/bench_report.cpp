#include "common/report/bench_report.hpp"
#include "common/report/svg_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace lsp::report {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string label(double v) {
  if (!std::isfinite(v)) return "NA";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

const char* colour(size_t i) {
  static const char* c[] = {"#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000"};
  return c[i % 8];
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write '" + tmp.string() + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + file.string() + "': " + ec.message());
}

namespace {

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

constexpr double kWidth = 860, kPanel = 340, kLeft = 70, kRight = 200, kTop = 40, kBottom = 50;

bool is_paper(const std::string& name) { return name.size() >= 7 && name.compare(name.size() - 7, 7, "(paper)") == 0; }

// A "(paper)" series takes the colour of the series before it, drawn pale, so ours and the paper's pair up.
std::vector<size_t> colour_slots(const BarChart& c) {
  std::vector<size_t> slot(c.series.size());
  size_t next = 0;
  for (size_t s = 0; s < c.series.size(); ++s) slot[s] = is_paper(c.series[s].name) && s > 0 ? slot[s - 1] : next++;
  return slot;
}

std::string fill(const BarChart& c, const std::vector<size_t>& slot, size_t s) {
  std::string f = std::string("fill=\"") + colour(slot[s]) + "\"";
  if (is_paper(c.series[s].name)) f += std::string(" fill-opacity=\"0.4\" stroke=\"") + colour(slot[s]) + "\"";
  return f;
}

// One chart panel with its top-left corner at y0.
void panel(const BarChart& c, double y0, std::ostream& o) {
  for (const BarSeries& s : c.series) {
    if (s.values.size() != c.groups.size())
      throw std::invalid_argument("BarChart '" + c.title + "': series '" + s.name + "' has " + std::to_string(s.values.size()) +
                                  " values for " + std::to_string(c.groups.size()) + " groups");
    if (!s.errors.empty() && s.errors.size() != s.values.size())
      throw std::invalid_argument("BarChart '" + c.title + "': series '" + s.name + "' has " + std::to_string(s.errors.size()) +
                                  " error bars for " + std::to_string(s.values.size()) + " values");
  }
  // Data range (top of the error bars included).
  double hi = 0.0, lo_pos = std::numeric_limits<double>::infinity(), hi_pos = 0.0;
  for (const BarSeries& s : c.series)
    for (size_t g = 0; g < s.values.size(); ++g) {
      const double v = s.values[g];
      if (!std::isfinite(v)) continue;
      const double top = v + (s.errors.empty() || !std::isfinite(s.errors[g]) ? 0.0 : s.errors[g]);
      hi = std::max(hi, top);
      if (v > 0) lo_pos = std::min(lo_pos, v), hi_pos = std::max(hi_pos, top);
    }
  const double plot_w = kWidth - kLeft - kRight, plot_h = kPanel - kTop - kBottom;
  const double x0 = kLeft, yb = y0 + kTop + plot_h;  // plot origin (bottom-left)
  double lmin = 0, lmax = 1, ymax = hi > 0 ? hi * 1.1 : 1.0;
  if (c.log_y) {
    if (!std::isfinite(lo_pos)) lo_pos = 1e-3, hi_pos = 1.0;
    lmin = std::floor(std::log10(lo_pos));
    lmax = std::ceil(std::log10(hi_pos * 1.01));
    if (lmax <= lmin) lmax = lmin + 1;
  }
  auto ypix = [&](double v) {
    if (c.log_y) return yb - plot_h * (std::log10(v) - lmin) / (lmax - lmin);
    return yb - plot_h * v / ymax;
  };
  o << "<text x=\"" << num(kWidth / 2) << "\" y=\"" << num(y0 + 22) << "\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">"
    << xml_escape(c.title) << "</text>\n";
  // Axes and ticks.
  o << "<line x1=\"" << num(x0) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(x0 + plot_w) << "\" y2=\"" << num(yb) << "\" stroke=\"#000\"/>\n";
  o << "<line x1=\"" << num(x0) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(x0) << "\" y2=\"" << num(yb - plot_h) << "\" stroke=\"#000\"/>\n";
  std::vector<double> ticks;
  if (c.log_y) {
    for (double e = lmin; e <= lmax + 1e-9; e += 1) ticks.push_back(std::pow(10.0, e));
  } else {
    const double raw = ymax / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
    for (double t = 0; t <= ymax + 1e-12; t += step) ticks.push_back(t);
  }
  for (double t : ticks) {
    const double y = ypix(t);
    o << "<line x1=\"" << num(x0 - 4) << "\" y1=\"" << num(y) << "\" x2=\"" << num(x0 + plot_w) << "\" y2=\"" << num(y)
      << "\" stroke=\"#ddd\"/>\n";
    o << "<text x=\"" << num(x0 - 7) << "\" y=\"" << num(y + 4) << "\" text-anchor=\"end\" font-size=\"11\">" << label(t) << "</text>\n";
  }
  o << "<text transform=\"translate(" << num(18) << "," << num(yb - plot_h / 2) << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">"
    << xml_escape(c.y_label) << (c.log_y ? " (log scale)" : "") << "</text>\n";
  // Bars.
  const std::vector<size_t> slot = colour_slots(c);
  const size_t G = c.groups.size(), S = std::max<size_t>(1, c.series.size());
  const double gw = G ? plot_w / G : plot_w, bw = 0.8 * gw / S;
  for (size_t g = 0; g < G; ++g) {
    const double gx = x0 + g * gw + 0.1 * gw;
    o << "<text x=\"" << num(x0 + (g + 0.5) * gw) << "\" y=\"" << num(yb + 18) << "\" text-anchor=\"middle\" font-size=\"12\">"
      << xml_escape(c.groups[g]) << "</text>\n";
    for (size_t s = 0; s < c.series.size(); ++s) {
      const double v = c.series[s].values[g];
      const double bx = gx + s * bw;
      const bool drawn = std::isfinite(v) && (!c.log_y || v > 0);
      if (!drawn) {
        o << "<text x=\"" << num(bx + bw / 2) << "\" y=\"" << num(yb - 4) << "\" text-anchor=\"middle\" font-size=\"9\">NA</text>\n";
        continue;
      }
      const double base = c.log_y ? yb : ypix(0.0);
      const double top = std::max(yb - plot_h, ypix(v));
      o << "<rect x=\"" << num(bx) << "\" y=\"" << num(top) << "\" width=\"" << num(bw * 0.92) << "\" height=\"" << num(std::max(0.0, base - top))
        << "\" " << fill(c, slot, s) << "><title>" << xml_escape(c.series[s].name + " " + c.groups[g] + ": " + label(v))
        << "</title></rect>\n";
      const double e = c.series[s].errors.empty() ? 0.0 : c.series[s].errors[g];
      if (std::isfinite(e) && e > 0) {
        const double lo = c.log_y ? std::max(v - e, std::pow(10.0, lmin)) : std::max(0.0, v - e);
        const double cx = bx + bw * 0.46, ylo = ypix(lo), yhi = std::max(yb - plot_h, ypix(v + e));
        o << "<line x1=\"" << num(cx) << "\" y1=\"" << num(ylo) << "\" x2=\"" << num(cx) << "\" y2=\"" << num(yhi) << "\" stroke=\"#000\"/>\n";
        o << "<line x1=\"" << num(cx - 3) << "\" y1=\"" << num(yhi) << "\" x2=\"" << num(cx + 3) << "\" y2=\"" << num(yhi) << "\" stroke=\"#000\"/>\n";
      }
      if (S <= 6)
        o << "<text x=\"" << num(bx + bw * 0.46) << "\" y=\"" << num(top - 3) << "\" text-anchor=\"middle\" font-size=\"8\">" << label(v)
          << "</text>\n";
    }
  }
  // Legend.
  for (size_t s = 0; s < c.series.size(); ++s) {
    const double ly = y0 + kTop + 8 + 18 * s, lx = kWidth - kRight + 12;
    o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly - 10) << "\" width=\"12\" height=\"12\" " << fill(c, slot, s) << "/>\n";
    o << "<text x=\"" << num(lx + 17) << "\" y=\"" << num(ly) << "\" font-size=\"12\">" << xml_escape(c.series[s].name) << "</text>\n";
  }
}

}  // namespace

MeanStd mean_std(const std::vector<double>& values) {
  MeanStd m;
  double s = 0;
  for (double v : values)
    if (std::isfinite(v)) s += v, ++m.n;
  if (m.n == 0) return {kNaN, kNaN, 0};
  m.mean = s / m.n;
  double q = 0;
  for (double v : values)
    if (std::isfinite(v)) q += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(q / m.n);
  return m;
}

double median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "NA";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string fixed(const MeanStd& m, int decimals) {
  if (m.n == 0) return "NA";
  return fixed(m.mean, decimals) + " ± " + fixed(m.std, decimals);
}

void Table::add_row(std::vector<std::string> row) {
  if (row.size() != columns.size())
    throw std::invalid_argument("Table::add_row: " + std::to_string(row.size()) + " cells for " + std::to_string(columns.size()) + " columns");
  rows.push_back(std::move(row));
}

void print_markdown(const Table& t, std::ostream& out) {
  auto cell = [](const std::string& s) {
    std::string e;
    for (char c : s) e += c == '|' ? std::string("\\|") : std::string(1, c);
    return e;
  };
  out << "|";
  for (const auto& c : t.columns) out << " " << cell(c) << " |";
  out << "\n|";
  for (size_t i = 0; i < t.columns.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& r : t.rows) {
    out << "|";
    for (const auto& c : r) out << " " << cell(c) << " |";
    out << "\n";
  }
  out.flush();
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + csv_cell(cells[i]);
  return s + "\n";
}

void write_csv(const Table& t, const std::filesystem::path& file) {
  std::string s = csv_line(t.columns);
  for (const auto& r : t.rows) s += csv_line(r);
  write_text(file, s);
}

Table parse_csv(const std::string& text, const std::string& name) {
  std::vector<std::vector<std::string>> lines;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') {
      quoted = true, any = true;
    } else if (c == ',') {
      row.push_back(cell), cell.clear(), any = true;
    } else if (c == '\n') {
      row.push_back(cell), cell.clear();
      lines.push_back(std::move(row)), row.clear(), any = false;
    } else if (c != '\r') {
      cell += c, any = true;
    }
  }
  if (quoted) throw std::runtime_error("'" + name + "': unterminated quoted cell");
  if (any) row.push_back(cell), lines.push_back(std::move(row));
  if (lines.empty()) throw std::runtime_error("'" + name + "': empty CSV (no header)");
  Table t;
  t.columns = lines.front();
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].size() != t.columns.size())
      throw std::runtime_error("'" + name + "' line " + std::to_string(i + 1) + ": " + std::to_string(lines[i].size()) + " cells for " +
                               std::to_string(t.columns.size()) + " columns");
    t.rows.push_back(lines[i]);
  }
  return t;
}

Table read_csv(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read '" + file.string() + "'");
  std::stringstream buf;
  buf << f.rdbuf();
  return parse_csv(buf.str(), file.string());
}

void write_svg(const std::vector<BarChart>& charts, const std::filesystem::path& file) {
  std::ostringstream o;
  const double h = kPanel * std::max<size_t>(1, charts.size());
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(kWidth) << "\" height=\"" << num(h) << "\" viewBox=\"0 0 " << num(kWidth)
    << " " << num(h) << "\" font-family=\"sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  for (size_t i = 0; i < charts.size(); ++i) panel(charts[i], kPanel * i, o);
  o << "</svg>\n";
  write_text(file, o.str());
}

void write_svg(const BarChart& chart, const std::filesystem::path& file) { write_svg(std::vector<BarChart>{chart}, file); }

}  // namespace lsp::report
