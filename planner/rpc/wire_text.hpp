#pragma once
// Text that goes on the wire: JSON serialised so that it can never throw, and client-supplied strings
// cut without splitting a UTF-8 character.

#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace lsp::planner {

/// j.dump() on one line; invalid UTF-8 in a string (which a parsed request cannot hold, but a handler
/// may produce) becomes U+FFFD instead of an exception, so a reply is never lost to its own text.
inline std::string wire_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// The longest prefix of s of at most max_bytes bytes that ends on a UTF-8 character boundary (s is
/// assumed valid UTF-8, as a parsed JSON string is).
inline std::string utf8_prefix(std::string_view s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return std::string(s);
  std::size_t n = max_bytes;
  // Back off over continuation bytes (10xxxxxx) so the cut lands before a lead byte.
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return std::string(s.substr(0, n));
}

}  // namespace lsp::planner
