#include "common/base/text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace lsp {

std::string join(const std::vector<std::string>& items, const std::string& sep, const std::string& empty) {
  if (items.empty()) return empty;
  std::string s = items.front();
  for (std::size_t i = 1; i < items.size(); ++i) s += sep + items[i];
  return s;
}

std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  // Whole numbers as integers (a limit of 3600000 reads so, not 3.6e+06).
  if (std::abs(v) < 1e15 && v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string outside_text(double value, double lo, double hi, bool lo_open, bool hi_open) {
  return number_text(value) + " is outside " + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
}

std::string outside_message(const std::string& field, double value, double lo, double hi, bool lo_open, bool hi_open) {
  return field + ": " + outside_text(value, lo, hi, lo_open, hi_open);
}

bool inside(double value, double lo, double hi, bool lo_open, bool hi_open) {
  if (std::isnan(value)) return false;
  const bool above = lo_open ? value > lo : value >= lo;
  const bool below = hi_open ? value < hi : value <= hi;
  return above && below;
}

void check_range(const std::string& field, double value, double lo, double hi, bool lo_open, bool hi_open) {
  if (!inside(value, lo, hi, lo_open, hi_open)) throw std::invalid_argument(outside_message(field, value, lo, hi, lo_open, hi_open));
}

std::string unknown_message(const std::string& field, const std::string& value, const std::vector<std::string>& allowed) {
  return field + ": unknown '" + value + "'; allowed: " + join(allowed);
}

}  // namespace lsp
