#pragma once
// Typed access to a request's named parameters for handlers: every failure is an InvalidParams that
// names the field, says what was expected and what came.

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/base/text.hpp"
#include "planner/rpc/rpc_error.hpp"

namespace lsp::planner {

namespace detail {

inline std::string json_kind(const nlohmann::json& v) {
  if (v.is_number_integer()) return "integer " + v.dump();
  if (v.is_number()) return "number " + v.dump();
  if (v.is_string()) return "string";
  return v.type_name();
}

template <class T>
T convert_param(const nlohmann::json& v, const std::string& field) {
  if constexpr (std::is_same_v<T, nlohmann::json>) {
    return v;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw InvalidParams(field, "expected a boolean, got " + json_kind(v));
    return v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    // 3.0 is accepted as 3: many JSON writers do not distinguish integers from floats.
    if (!v.is_number() || (v.is_number_float() && std::floor(v.get<double>()) != v.get<double>()))
      throw InvalidParams(field, "expected an integer, got " + json_kind(v));
    const double d = v.get<double>();
    if (d < static_cast<double>(std::numeric_limits<T>::min()) ||
        d > static_cast<double>(std::numeric_limits<T>::max()))
      throw InvalidParams(field, "integer " + v.dump() + " does not fit the allowed range");
    return v.is_number_float() ? static_cast<T>(d) : v.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw InvalidParams(field, "expected a number, got " + json_kind(v));
    return v.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw InvalidParams(field, "expected a string, got " + json_kind(v));
    return v.get<std::string>();
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (!v.is_array()) throw InvalidParams(field, "expected an array of numbers, got " + json_kind(v));
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number())
        throw InvalidParams(field + "[" + std::to_string(i) + "]", "expected a number, got " + json_kind(v[i]));
      out.push_back(v[i].get<double>());
    }
    return out;
  } else {
    static_assert(!sizeof(T), "convert_param: unsupported type");
  }
}

}  // namespace detail

/// params[field] as T (bool, an integer type, a floating type, std::string, std::vector<double> or
/// nlohmann::json); throws InvalidParams if it is missing or has another type.
template <class T>
T require_param(const nlohmann::json& params, const std::string& field) {
  if (!params.is_object() || !params.contains(field)) throw InvalidParams(field, "required but missing");
  return detail::convert_param<T>(params.at(field), field);
}

/// params[field] as T, or `fallback` if absent or null; a present value of another type still throws.
template <class T>
T optional_param(const nlohmann::json& params, const std::string& field, T fallback) {
  if (!params.is_object() || !params.contains(field) || params.at(field).is_null()) return fallback;
  return detail::convert_param<T>(params.at(field), field);
}

/// Throws InvalidParams naming `field` unless lo <= value <= hi.
template <class T>
T check_range(const std::string& field, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi))
    throw InvalidParams(field, outside_text(static_cast<double>(value), static_cast<double>(lo), static_cast<double>(hi)));
  return value;
}

}  // namespace lsp::planner
