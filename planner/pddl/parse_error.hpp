#pragma once
// ParseError: a PDDL input error located at file, line and column, with the chain of enclosing
// constructs ("in action pivot: in precondition: ...") collected while the parser unwinds.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lsp::planner::pddl {

/// A position in a source text; line and column are 1-based, column counts bytes (a tab is one).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

class ParseError : public std::runtime_error {
 public:
  ParseError(SourceLocation where, std::string message);

  const SourceLocation& where() const { return where_; }
  /// The bare message, without location or context.
  const std::string& message() const { return message_; }
  /// Enclosing constructs, outermost first.
  const std::vector<std::string>& context() const { return context_; }

  /// Prepends an enclosing construct; called by each level of the parser as the error passes it.
  void add_context(std::string what);

  /// "<file> [line L, col C] <context 1>: <context 2>: <message>".
  const char* what() const noexcept override { return full_.c_str(); }

 private:
  void rebuild();

  SourceLocation where_;
  std::string message_;
  std::vector<std::string> context_;
  std::string full_;
};

/// Runs body(); a ParseError escaping it gets `what` as its next-outer context.
template <class Body>
decltype(auto) with_context(const std::string& what, Body&& body) {
  try {
    return std::forward<Body>(body)();
  } catch (ParseError& e) {
    e.add_context(what);
    throw;
  }
}

}  // namespace lsp::planner::pddl
