#include "planner/pddl/parse_error.hpp"

namespace lsp::planner::pddl {

ParseError::ParseError(SourceLocation where, std::string message)
    : std::runtime_error(message), where_(std::move(where)), message_(std::move(message)) {
  rebuild();
}

void ParseError::add_context(std::string what) {
  context_.insert(context_.begin(), std::move(what));
  rebuild();
}

void ParseError::rebuild() {
  full_ = where_.file.empty() ? std::string("<input>") : where_.file;
  full_ += " [line " + std::to_string(where_.line) + ", col " + std::to_string(where_.column) + "] ";
  for (const std::string& c : context_) full_ += c + ": ";
  full_ += message_;
}

}  // namespace lsp::planner::pddl
