#pragma once
// A config struct's fields listed once — name, member, allowed range — and read from JSON, written to
// JSON and checked from that one list, so the parser, the printer and the validator cannot drift.

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/base/text.hpp"

namespace lsp {

template <class C>
struct ConfigField {
  const char* key;
  /// Exactly one member: a whole number, a real number or a flag (a flag ignores the range).
  int C::*whole = nullptr;
  double C::*real = nullptr;
  bool C::*flag = nullptr;
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;

  static ConfigField integer(const char* k, int C::*m, double lo, double hi) { return {k, m, nullptr, nullptr, lo, hi}; }
  static ConfigField number(const char* k, double C::*m, double lo, double hi, bool lo_open = false, bool hi_open = false) {
    return {k, nullptr, m, nullptr, lo, hi, lo_open, hi_open};
  }
  static ConfigField boolean(const char* k, bool C::*m) { return {k, nullptr, nullptr, m}; }
};

/// Throws std::invalid_argument("NAME.KEY: VALUE is outside [LO, HI]") for the first field of `c`
/// outside its range.
template <class C>
void check_fields(const std::vector<ConfigField<C>>& fields, const C& c, const std::string& name) {
  for (const auto& f : fields) {
    if (f.flag) continue;
    const double v = f.whole ? static_cast<double>(c.*(f.whole)) : c.*(f.real);
    check_range(name + "." + f.key, v, f.lo, f.hi, f.lo_open, f.hi_open);
  }
}

/// Throws std::invalid_argument("LABEL: VALUE is outside [LO, HI]") when field `key` of `c` is outside
/// its range (a flag that sets one field names the flag as LABEL); std::logic_error for a key the list
/// does not have.
template <class C>
void check_field(const std::vector<ConfigField<C>>& fields, const std::string& key, const C& c, const std::string& label) {
  for (const auto& f : fields) {
    if (key != f.key) continue;
    if (f.flag) return;
    const double v = f.whole ? static_cast<double>(c.*(f.whole)) : c.*(f.real);
    check_range(label, v, f.lo, f.hi, f.lo_open, f.hi_open);
    return;
  }
  throw std::logic_error("check_field: no field '" + key + "'");
}

/// Every field of `c` into the JSON object `out` under its key (whole numbers as integers).
template <class C>
void write_fields(const std::vector<ConfigField<C>>& fields, const C& c, nlohmann::json& out) {
  for (const auto& f : fields) {
    if (f.flag) out[f.key] = c.*(f.flag);
    else if (f.whole) out[f.key] = c.*(f.whole);
    else out[f.key] = c.*(f.real);
  }
}

/// The fields `o` sets, over the values `c` holds; throws std::invalid_argument naming NAME.KEY for a
/// value of the wrong type, a fraction where a whole number belongs, a value out of range or a key
/// the list does not have.
template <class C>
C read_fields(const std::vector<ConfigField<C>>& fields, const nlohmann::json& o, const std::string& name, C c) {
  if (!o.is_object()) throw std::invalid_argument(name + ": options must be a JSON object, got " + o.dump());
  for (const auto& [key, v] : o.items()) {
    const ConfigField<C>* f = nullptr;
    for (const auto& x : fields)
      if (key == x.key) f = &x;
    if (!f) {
      std::vector<std::string> keys;
      for (const auto& x : fields) keys.push_back(x.key);
      throw std::invalid_argument(unknown_message(name + " option", key, keys));
    }
    const std::string field = name + "." + key;
    if (f->flag) {
      if (!v.is_boolean()) throw std::invalid_argument(field + ": expected true or false, got " + v.dump());
      c.*(f->flag) = v.template get<bool>();
      continue;
    }
    if (!v.is_number()) throw std::invalid_argument(field + ": expected a number, got " + v.dump());
    const double x = v.template get<double>();
    check_range(field, x, f->lo, f->hi, f->lo_open, f->hi_open);
    if (f->whole) {
      if (x != std::floor(x)) throw std::invalid_argument(field + ": " + number_text(x) + " is not a whole number");
      c.*(f->whole) = static_cast<int>(x);
    } else {
      c.*(f->real) = x;
    }
  }
  return c;
}

}  // namespace lsp
