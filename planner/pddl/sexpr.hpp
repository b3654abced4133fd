#pragma once
// SExpr: one located node of a parenthesised PDDL text (a word or a list), and the reader that
// turns a text into exactly one top-level list, with located errors for stray or missing parens.

#include <string>
#include <string_view>
#include <vector>

#include "planner/pddl/parse_error.hpp"

namespace lsp::planner::pddl {

struct SExpr {
  enum class Kind { word, list };

  Kind kind = Kind::word;
  /// A word as written (PDDL is case-insensitive: compare with `key`).
  std::string text;
  /// The word lower-cased, the form used for every lookup.
  std::string key;
  std::vector<SExpr> items;
  /// Where the word or the list's '(' starts.
  SourceLocation where;
  /// Where a list's ')' is (equal to `where` for a word).
  SourceLocation end;

  bool is_word() const { return kind == Kind::word; }
  bool is_list() const { return kind == Kind::list; }
  /// A word whose lower-cased form is `k`.
  bool is_word(std::string_view k) const { return is_word() && key == k; }
  /// A non-empty list whose first item is the word `k` (e.g. "(and ...)", "(:action ...)").
  bool is_form(std::string_view k) const { return is_list() && !items.empty() && items[0].is_word(k); }
};

/// Lower-cases ASCII letters (PDDL identifiers are case-insensitive).
std::string lower(std::string_view s);

/// Reads the single top-level list of `text`; `file` only names the source in errors. Comments run
/// from ';' to the end of the line. Throws ParseError for an empty text, a ')' without its '(', a
/// '(' never closed (unexpected end of file), lists nested deeper than 256, or anything after the
/// top-level list.
SExpr read_sexpr(std::string_view text, const std::string& file);

}  // namespace lsp::planner::pddl
