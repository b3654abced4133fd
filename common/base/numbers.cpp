#include "common/base/numbers.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "common/base/angles.hpp"

namespace lsp {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// std::stod on the whole of `s`, or nullopt.
std::optional<double> whole_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

double parse_number_text(const std::string& raw) {
  const std::string s = trim(raw);
  const auto fail = [&] {
    return std::invalid_argument("cannot read '" + raw + "': expected a number or an angle like pi, -pi/2, 3pi/4");
  };
  if (auto v = whole_double(s)) {
    if (!std::isfinite(*v)) throw fail();
    return *v;
  }
  const std::size_t p = s.find("pi");
  if (p == std::string::npos) throw fail();
  std::size_t i = 0;
  double sign = 1.0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) sign = s[i++] == '-' ? -1.0 : 1.0;
  double coefficient = 1.0, divisor = 1.0;
  if (p > i) {
    std::string c = s.substr(i, p - i);
    if (!c.empty() && c.back() == '*') c.pop_back();
    const auto v = whole_double(c);
    if (!v) throw fail();
    coefficient = *v;
  }
  if (p + 2 < s.size()) {
    if (s[p + 2] != '/') throw fail();
    const auto v = whole_double(s.substr(p + 3));
    if (!v || *v == 0.0) throw fail();
    divisor = *v;
  }
  const double v = sign * coefficient * kPi / divisor;
  if (!std::isfinite(v)) throw fail();
  return v;
}

double parse_number_json(const nlohmann::json& value, const std::string& field) {
  if (value.is_number()) {
    const double v = value.get<double>();
    if (!std::isfinite(v)) throw std::invalid_argument(field + ": must be finite");
    return v;
  }
  if (!value.is_string()) throw std::invalid_argument(field + ": expected a number or an angle like \"-pi/2\", got " + value.dump());
  try {
    return parse_number_text(value.get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
}

}  // namespace lsp
