#include "planner/pddl/sexpr.hpp"

#include <cctype>

namespace lsp::planner::pddl {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

namespace {

struct Token {
  enum class Kind { open, close, word, end };
  Kind kind = Kind::end;
  std::string text;
  SourceLocation where;
};

// A lexer that tracks line and column so that every token, and the end of the text, is located.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  Token next() {
    skip_blanks_and_comments();
    Token t;
    t.where = here();
    if (pos_ >= text_.size()) return t;
    const char c = text_[pos_];
    if (c == '(' || c == ')') {
      t.kind = c == '(' ? Token::Kind::open : Token::Kind::close;
      t.text = std::string(1, c);
      advance();
      return t;
    }
    if (!std::isprint(static_cast<unsigned char>(c)))
      throw ParseError(t.where, "unexpected character (byte " + std::to_string(static_cast<unsigned char>(c)) + ")");
    t.kind = Token::Kind::word;
    const std::size_t start = pos_;
    while (pos_ < text_.size()) {
      const char d = text_[pos_];
      if (d == '(' || d == ')' || d == ';' || std::isspace(static_cast<unsigned char>(d))) break;
      if (!std::isprint(static_cast<unsigned char>(d)))
        throw ParseError(here(), "unexpected character (byte " + std::to_string(static_cast<unsigned char>(d)) + ")");
      advance();
    }
    t.text = std::string(text_.substr(start, pos_ - start));
    return t;
  }

 private:
  SourceLocation here() const { return {file_, line_, column_}; }

  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  void skip_blanks_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else if (c == ';') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else {
        break;
      }
    }
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

SExpr word(const Token& t) {
  SExpr e;
  e.kind = SExpr::Kind::word;
  e.text = t.text;
  e.key = lower(t.text);
  e.where = t.where;
  e.end = t.where;
  return e;
}

constexpr std::size_t max_nesting = 256;

// Iterative, so that a deeply nested (hostile) input cannot overflow the stack.
SExpr read_list(Lexer& lex, const Token& open) {
  std::vector<SExpr> stack;
  SExpr root;
  root.kind = SExpr::Kind::list;
  root.where = open.where;
  stack.push_back(std::move(root));
  while (true) {
    const Token t = lex.next();
    switch (t.kind) {
      case Token::Kind::open: {
        // Bounded so that the recursive consumers (and the tree's destructor) cannot overflow.
        if (stack.size() >= max_nesting)
          throw ParseError(t.where, "lists nested deeper than " + std::to_string(max_nesting));
        SExpr e;
        e.kind = SExpr::Kind::list;
        e.where = t.where;
        stack.push_back(std::move(e));
        break;
      }
      case Token::Kind::close: {
        SExpr done = std::move(stack.back());
        stack.pop_back();
        done.end = t.where;
        if (stack.empty()) return done;
        stack.back().items.push_back(std::move(done));
        break;
      }
      case Token::Kind::word:
        stack.back().items.push_back(word(t));
        break;
      case Token::Kind::end: {
        const SourceLocation& o = stack.back().where;
        throw ParseError(t.where, "unexpected end of file: '(' opened at line " + std::to_string(o.line) +
                                      ", col " + std::to_string(o.column) + " is never closed");
      }
    }
  }
}

}  // namespace

SExpr read_sexpr(std::string_view text, const std::string& file) {
  Lexer lex(text, file);
  const Token first = lex.next();
  if (first.kind == Token::Kind::end) throw ParseError(first.where, "unexpected end of file: expected '(define'");
  if (first.kind == Token::Kind::close) throw ParseError(first.where, "unbalanced parentheses: ')' without a matching '('");
  if (first.kind == Token::Kind::word)
    throw ParseError(first.where, "expected '(' to start the definition, found '" + first.text + "'");
  SExpr top = read_list(lex, first);
  const Token rest = lex.next();
  if (rest.kind == Token::Kind::close)
    throw ParseError(rest.where, "unbalanced parentheses: ')' without a matching '('");
  if (rest.kind != Token::Kind::end)
    throw ParseError(rest.where, "unexpected '" + rest.text + "' after the end of the definition");
  return top;
}

}  // namespace lsp::planner::pddl
