#pragma once
// The project's wording for lists and limits, so that every error reads the same: names joined with
// ", ", and "FIELD: VALUE is outside [LO, HI]" for a value out of its range.

#include <string>
#include <vector>

namespace lsp {

/// The items joined by `sep`; `empty` when there are none.
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ", const std::string& empty = "");

/// A number as the messages show it: whole numbers as integers, else the shortest form that reads
/// back as the same double.
std::string number_text(double v);

/// "VALUE is outside [LO, HI]" (an open end gets a parenthesis), for errors that name the field apart.
std::string outside_text(double value, double lo, double hi, bool lo_open = false, bool hi_open = false);

/// "FIELD: VALUE is outside [LO, HI]".
std::string outside_message(const std::string& field, double value, double lo, double hi, bool lo_open = false, bool hi_open = false);

/// Whether lo <= value <= hi (an open end excludes it); NaN is never inside.
bool inside(double value, double lo, double hi, bool lo_open = false, bool hi_open = false);

/// Throws std::invalid_argument(outside_message(...)) when `value` is not inside.
void check_range(const std::string& field, double value, double lo, double hi, bool lo_open = false, bool hi_open = false);

/// "FIELD: unknown 'VALUE'; allowed: a, b, c".
std::string unknown_message(const std::string& field, const std::string& value, const std::vector<std::string>& allowed);

}  // namespace lsp
