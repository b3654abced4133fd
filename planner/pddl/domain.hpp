#pragma once
// The lifted PDDL model (:strips :typing :negative-preconditions :equality): a Domain of types,
// constants, predicates and actions, a Problem of objects, init and optional goal, and their parsers.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "planner/pddl/parse_error.hpp"

namespace lsp::planner::pddl {

/// Whether two PDDL names are the same name: PDDL compares names case-insensitively (ASCII).
bool iequals(std::string_view a, std::string_view b);

/// Type 0 is always the root type `object`; every other type has a parent. A parent named after '-'
/// in :types must itself be declared in :types (or be `object`), so that a misspelt parent is an error.
struct Type {
  std::string name;
  int parent = -1;
};

/// A declared name with its type (a parameter, a constant or an object).
struct TypedName {
  std::string name;
  int type = 0;
};

struct Predicate {
  std::string name;
  std::vector<TypedName> parameters;
};

/// An argument of a literal: an action parameter (in actions) or an object (constants included).
struct Term {
  enum class Kind { parameter, object };
  Kind kind = Kind::object;
  int index = 0;
  bool operator==(const Term& o) const { return kind == o.kind && index == o.index; }
};

/// (P t1 .. tn), (not (P ...)), (= a b) or (not (= a b)); for equality `predicate` is -1.
struct Literal {
  bool negated = false;
  bool equality = false;
  int predicate = -1;
  std::vector<Term> args;
};

struct Action {
  std::string name;
  std::vector<TypedName> parameters;
  /// A conjunction.
  std::vector<Literal> precondition;
  /// A conjunction of atoms (added) and negated atoms (deleted); never equality.
  std::vector<Literal> effect;
};

struct Domain {
  std::string name;
  /// As written, lower-cased, e.g. ":strips"; ":strips" alone if the domain declares none.
  std::vector<std::string> requirements;
  std::vector<Type> types;
  /// Object terms in actions index this list; Problem::objects starts with the same entries.
  std::vector<TypedName> constants;
  std::vector<Predicate> predicates;
  std::vector<Action> actions;

  bool has_requirement(std::string_view r) const;
  /// Index or -1; names compare case-insensitively.
  int find_type(std::string_view name) const;
  int find_predicate(std::string_view name) const;
  int find_constant(std::string_view name) const;
  int find_action(std::string_view name) const;
  /// Whether `type` is `ancestor` or inherits from it.
  bool is_subtype(int type, int ancestor) const;
};

/// A ground atom: a predicate applied to objects (indices into Problem::objects).
struct GroundAtom {
  int predicate = -1;
  std::vector<int> objects;
};

struct Problem {
  std::string name;
  std::string domain_name;
  /// The domain's constants first (same indices), then the problem's objects.
  std::vector<TypedName> objects;
  /// The atoms true initially; all others are false (closed world).
  std::vector<GroundAtom> init;
  bool has_goal = false;
  /// A conjunction of ground literals (Term::Kind::object only).
  std::vector<Literal> goal;

  int find_object(std::string_view name) const;
};

/// Parses a domain; `file` names the source in errors. Throws ParseError.
Domain parse_domain(std::string_view text, const std::string& file = "domain.pddl");
/// Parses a problem of `domain`; throws ParseError, also when (:domain ...) names another domain.
Problem parse_problem(std::string_view text, const Domain& domain, const std::string& file = "problem.pddl");

/// Reads and parses a file; a file that cannot be read throws std::runtime_error naming it.
Domain load_domain(const std::filesystem::path& path);
Problem load_problem(const std::filesystem::path& path, const Domain& domain);

/// Parses one ground literal, "(P a b)" or "(not (P a b))" (also "(= a b)" with :equality), against
/// a problem; `source` names the text in errors (e.g. "symbolic_goal[2]"). Throws ParseError.
Literal parse_ground_literal(std::string_view text, const Domain& domain, const Problem& problem,
                             const std::string& source);

}  // namespace lsp::planner::pddl
