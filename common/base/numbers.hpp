#pragma once
// Numbers as users write them in domain files, requests and flags: a decimal number, or an angle
// as a multiple of pi ("pi", "-pi/2", "3pi/4", "0.5*pi"). One grammar for every reader.

#include <string>

#include <nlohmann/json.hpp>

namespace lsp {

/// The value of `text` (spaces around it ignored). Throws std::invalid_argument quoting the text
/// and the grammar when it is neither a finite number nor [sign][coefficient[*]]pi[/divisor].
double parse_number_text(const std::string& text);

/// A JSON number, or a string parse_number_text reads. Throws std::invalid_argument starting with
/// `field` when it is neither, or not finite.
double parse_number_json(const nlohmann::json& value, const std::string& field);

}  // namespace lsp
