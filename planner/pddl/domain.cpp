#include "planner/pddl/domain.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "planner/pddl/sexpr.hpp"

namespace lsp::planner::pddl {

namespace {

const std::vector<std::string>& supported_requirements() {
  static const std::vector<std::string> r = {":strips", ":typing", ":negative-preconditions", ":equality"};
  return r;
}

template <class T>
int find_named(const std::vector<T>& v, std::string_view name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (iequals(v[i].name, name)) return static_cast<int>(i);
  return -1;
}

std::string describe(const SExpr& e) { return e.is_word() ? "'" + e.text + "'" : std::string("a list"); }

bool valid_name(std::string_view s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

const SExpr& expect_list(const SExpr& e, const std::string& what) {
  if (!e.is_list()) throw ParseError(e.where, "expected " + what + ", found " + describe(e));
  return e;
}

// A name (of a domain, type, predicate, action, constant or object).
const std::string& expect_name(const SExpr& e, const std::string& what) {
  if (!e.is_word() || !valid_name(e.text))
    throw ParseError(e.where, "expected " + what + " (a name: a letter, then letters, digits, '-' or '_'), found " +
                                  describe(e));
  return e.text;
}

const std::string& expect_variable(const SExpr& e) {
  if (!e.is_word() || e.text.size() < 2 || e.text[0] != '?' || !valid_name(std::string_view(e.text).substr(1)))
    throw ParseError(e.where, "expected a variable ('?' and a name), found " + describe(e));
  return e.text;
}

// The head word of a form, e.g. "(domain npm)" must be headed by "domain".
void expect_head(const SExpr& list, std::string_view head, const std::string& what) {
  if (list.items.empty() || !list.items[0].is_word(head))
    throw ParseError(list.items.empty() ? list.where : list.items[0].where,
                     "expected " + what + " '(" + std::string(head) + " ...)', found " +
                         (list.items.empty() ? std::string("an empty list") : describe(list.items[0])));
}

void require(const Domain& d, std::string_view requirement, const SExpr& at, const std::string& what) {
  if (!d.has_requirement(requirement))
    throw ParseError(at.where, what + " needs the requirement " + std::string(requirement) +
                                   " in the domain's :requirements");
}

int parse_type_name(const Domain& d, const SExpr& e) {
  if (e.is_form("either")) throw ParseError(e.where, "'either' types are not supported");
  const std::string& name = expect_name(e, "a type name");
  const int t = d.find_type(name);
  if (t < 0) throw ParseError(e.where, "unknown type '" + name + "'");
  return t;
}

struct TypedEntry {
  const SExpr* name;
  const SExpr* type;  // nullptr: untyped, i.e. `object`
};

// "a b - t c - u d": each name takes the type after the next '-', names at the end are `object`.
std::vector<TypedEntry> split_typed_list(const Domain& d, const std::vector<SExpr>& items, std::size_t begin) {
  std::vector<TypedEntry> out;
  std::size_t pending = 0;
  for (std::size_t i = begin; i < items.size(); ++i) {
    const SExpr& e = items[i];
    if (e.is_word("-")) {
      require(d, ":typing", e, "a typed list");
      if (i + 1 >= items.size()) throw ParseError(e.where, "expected a type name after '-'");
      if (pending == 0) throw ParseError(e.where, "'-' with no names before it");
      const SExpr& type = items[++i];
      for (std::size_t k = out.size() - pending; k < out.size(); ++k) out[k].type = &type;
      pending = 0;
    } else {
      out.push_back({&e, nullptr});
      ++pending;
    }
  }
  return out;
}

// Names must be unique within `scope` (case-insensitively).
void check_unique(const std::vector<TypedName>& scope, const SExpr& e, const std::string& what) {
  if (find_named(scope, e.text) >= 0) throw ParseError(e.where, "duplicate " + what + " '" + e.text + "'");
}

std::vector<TypedName> parse_variables(const Domain& d, const std::vector<SExpr>& items, std::size_t begin) {
  std::vector<TypedName> vars;
  for (const TypedEntry& t : split_typed_list(d, items, begin)) {
    expect_variable(*t.name);
    check_unique(vars, *t.name, "variable");
    vars.push_back({t.name->text, t.type ? parse_type_name(d, *t.type) : 0});
  }
  return vars;
}

// Where names in a literal are looked up: action parameters (none in a problem) and objects.
struct Scope {
  const std::vector<TypedName>* parameters = nullptr;
  const std::vector<TypedName>* objects = nullptr;
  const char* object_word = "object";
};

struct TypedTerm {
  Term term;
  int type = 0;
};

TypedTerm parse_term(const SExpr& e, const Scope& scope) {
  if (e.is_word() && !e.text.empty() && e.text[0] == '?') {
    expect_variable(e);
    const int i = scope.parameters ? find_named(*scope.parameters, e.text) : -1;
    if (i < 0) throw ParseError(e.where, "undeclared variable '" + e.text + "'");
    return {{Term::Kind::parameter, i}, (*scope.parameters)[static_cast<std::size_t>(i)].type};
  }
  const std::string& name = expect_name(e, std::string("a variable or ") + scope.object_word);
  const int i = find_named(*scope.objects, name);
  if (i < 0) throw ParseError(e.where, std::string("undeclared ") + scope.object_word + " '" + name + "'");
  return {{Term::Kind::object, i}, (*scope.objects)[static_cast<std::size_t>(i)].type};
}

// An atom "(P t...)" or "(= a b)"; arity and argument types are checked.
Literal parse_atom(const Domain& d, const SExpr& e, const Scope& scope) {
  expect_list(e, "an atom '(predicate args...)'");
  if (e.items.empty()) throw ParseError(e.where, "expected an atom '(predicate args...)', found an empty list");
  const SExpr& head = e.items[0];
  Literal lit;
  if (head.is_word("=")) {
    require(d, ":equality", head, "'='");
    if (e.items.size() != 3)
      throw ParseError(head.where, "wrong number of arguments for '=': expected 2, got " +
                                       std::to_string(e.items.size() - 1));
    lit.equality = true;
    for (std::size_t i = 1; i < 3; ++i) lit.args.push_back(parse_term(e.items[i], scope).term);
    return lit;
  }
  const std::string& name = expect_name(head, "a predicate name");
  lit.predicate = d.find_predicate(name);
  if (lit.predicate < 0) throw ParseError(head.where, "unknown predicate '" + name + "'");
  const Predicate& p = d.predicates[static_cast<std::size_t>(lit.predicate)];
  const std::size_t got = e.items.size() - 1;
  if (got != p.parameters.size())
    throw ParseError(head.where, "wrong number of arguments for predicate '" + p.name + "': expected " +
                                     std::to_string(p.parameters.size()) + ", got " + std::to_string(got));
  for (std::size_t i = 0; i < got; ++i) {
    const SExpr& a = e.items[i + 1];
    const TypedTerm t = parse_term(a, scope);
    const TypedName& want = p.parameters[i];
    if (!d.is_subtype(t.type, want.type))
      throw ParseError(a.where, "argument '" + a.text + "' of type '" + d.types[static_cast<std::size_t>(t.type)].name +
                                    "' does not fit parameter " + want.name + " - " +
                                    d.types[static_cast<std::size_t>(want.type)].name + " of predicate '" + p.name + "'");
    lit.args.push_back(t.term);
  }
  return lit;
}

// A conjunction of literals: "()", a literal, or nested "(and ...)".
void parse_condition(const Domain& d, const SExpr& e, const Scope& scope, std::vector<Literal>& out) {
  expect_list(e, "a condition");
  if (e.items.empty()) return;
  const SExpr& head = e.items[0];
  if (head.is_word("and")) {
    for (std::size_t i = 1; i < e.items.size(); ++i) parse_condition(d, e.items[i], scope, out);
    return;
  }
  if (head.is_word("not")) {
    if (e.items.size() != 2)
      throw ParseError(head.where, "'not' takes one atom, got " + std::to_string(e.items.size() - 1));
    const SExpr& inner = e.items[1];
    if (inner.is_list() && !inner.items.empty() && inner.items[0].is_word() &&
        (inner.items[0].key == "and" || inner.items[0].key == "or" || inner.items[0].key == "not" ||
         inner.items[0].key == "imply" || inner.items[0].key == "exists" || inner.items[0].key == "forall"))
      throw ParseError(inner.where, "only atoms can be negated, found '(" + inner.items[0].text + " ...)'");
    Literal lit = parse_atom(d, inner, scope);
    if (!lit.equality) require(d, ":negative-preconditions", head, "a negative condition");
    lit.negated = true;
    out.push_back(std::move(lit));
    return;
  }
  for (const char* unsupported : {"or", "imply", "exists", "forall", "when"})
    if (head.is_word(unsupported))
      throw ParseError(head.where, "unsupported condition '" + head.text +
                                       "' (supported: and, not, =, atoms)");
  out.push_back(parse_atom(d, e, scope));
}

void parse_effect(const Domain& d, const SExpr& e, const Scope& scope, std::vector<Literal>& out) {
  expect_list(e, "an effect");
  if (e.items.empty()) return;
  const SExpr& head = e.items[0];
  if (head.is_word("and")) {
    for (std::size_t i = 1; i < e.items.size(); ++i) parse_effect(d, e.items[i], scope, out);
    return;
  }
  bool negated = false;
  const SExpr* atom = &e;
  if (head.is_word("not")) {
    if (e.items.size() != 2)
      throw ParseError(head.where, "'not' takes one atom, got " + std::to_string(e.items.size() - 1));
    negated = true;
    atom = &e.items[1];
  } else {
    for (const char* unsupported : {"when", "forall", "increase", "decrease", "assign", "or"})
      if (head.is_word(unsupported))
        throw ParseError(head.where, "unsupported effect '" + head.text + "' (supported: and, not, atoms)");
  }
  if (atom->is_form("=")) throw ParseError(atom->items[0].where, "'=' cannot be an effect");
  Literal lit = parse_atom(d, *atom, scope);
  lit.negated = negated;
  out.push_back(std::move(lit));
}

void parse_requirements(const SExpr& section, std::vector<std::string>& out) {
  for (std::size_t i = 1; i < section.items.size(); ++i) {
    const SExpr& r = section.items[i];
    if (!r.is_word() || r.text.empty() || r.text[0] != ':')
      throw ParseError(r.where, "expected a requirement such as ':strips', found " + describe(r));
    const auto& ok = supported_requirements();
    if (std::find(ok.begin(), ok.end(), r.key) == ok.end())
      throw ParseError(r.where, "unsupported requirement '" + r.text +
                                    "' (supported: :strips, :typing, :negative-preconditions, :equality)");
    if (std::find(out.begin(), out.end(), r.key) == out.end()) out.push_back(r.key);
  }
}

void parse_types(Domain& d, const SExpr& section) {
  require(d, ":typing", section.items[0], "':types'");
  const std::vector<TypedEntry> entries = split_typed_list(d, section.items, 1);
  // Declare every name first: PDDL lets a parent be declared after its children.
  for (const TypedEntry& t : entries) {
    const std::string& name = expect_name(*t.name, "a type name");
    if (iequals(name, "object")) continue;
    if (d.find_type(name) >= 0) throw ParseError(t.name->where, "duplicate type '" + name + "'");
    d.types.push_back({name, 0});
  }
  for (const TypedEntry& t : entries) {
    if (!t.type) continue;
    const int child = d.find_type(t.name->text);
    const int parent = parse_type_name(d, *t.type);
    if (child == 0) {
      if (parent != 0) throw ParseError(t.name->where, "the root type 'object' cannot have a parent");
      continue;
    }
    d.types[static_cast<std::size_t>(child)].parent = parent;
  }
  for (std::size_t t = 1; t < d.types.size(); ++t) {
    int at = static_cast<int>(t);
    for (std::size_t steps = 0; at != 0; ++steps) {
      if (steps > d.types.size())
        throw ParseError(section.where, "type '" + d.types[t].name + "' inherits from itself");
      at = d.types[static_cast<std::size_t>(at)].parent;
    }
  }
}

std::vector<TypedName> parse_objects(const Domain& d, const SExpr& section, std::vector<TypedName> scope,
                                     const std::string& word) {
  for (const TypedEntry& t : split_typed_list(d, section.items, 1)) {
    const std::string& name = expect_name(*t.name, "a name of " + word);
    check_unique(scope, *t.name, word);
    scope.push_back({name, t.type ? parse_type_name(d, *t.type) : 0});
  }
  return scope;
}

void parse_predicates(Domain& d, const SExpr& section) {
  for (std::size_t i = 1; i < section.items.size(); ++i) {
    const SExpr& p = expect_list(section.items[i], "a predicate declaration '(name ?x - type ...)'");
    if (p.items.empty())
      throw ParseError(p.where, "expected a predicate declaration '(name ?x - type ...)', found an empty list");
    const std::string& name = expect_name(p.items[0], "a predicate name");
    if (d.find_predicate(name) >= 0) throw ParseError(p.items[0].where, "duplicate predicate '" + name + "'");
    Predicate pred{name, with_context("in predicate " + name, [&] { return parse_variables(d, p.items, 1); })};
    d.predicates.push_back(std::move(pred));
  }
}

Action parse_action(const Domain& d, const SExpr& section) {
  if (section.items.size() < 2) throw ParseError(section.end, "expected an action name after ':action'");
  Action a;
  a.name = expect_name(section.items[1], "an action name");
  if (d.find_action(a.name) >= 0) throw ParseError(section.items[1].where, "duplicate action '" + a.name + "'");
  return with_context("in action " + a.name, [&] {
    bool seen_parameters = false, seen_precondition = false, seen_effect = false;
    for (std::size_t i = 2; i < section.items.size(); i += 2) {
      const SExpr& key = section.items[i];
      if (!key.is_word() || key.text.empty() || key.text[0] != ':')
        throw ParseError(key.where, "expected ':parameters', ':precondition' or ':effect', found " + describe(key));
      if (i + 1 >= section.items.size()) throw ParseError(section.end, "expected a value after '" + key.text + "'");
      const SExpr& value = section.items[i + 1];
      auto once = [&](bool& seen) {
        if (seen) throw ParseError(key.where, "duplicate '" + key.text + "'");
        seen = true;
      };
      if (key.key == ":parameters") {
        once(seen_parameters);
        if (seen_precondition || seen_effect)
          throw ParseError(key.where, "':parameters' must come before ':precondition' and ':effect'");
        a.parameters = with_context("in parameters", [&] {
          expect_list(value, "a parameter list '(?x - type ...)'");
          return parse_variables(d, value.items, 0);
        });
      } else if (key.key == ":precondition") {
        once(seen_precondition);
        const Scope scope{&a.parameters, &d.constants, "constant"};
        with_context("in precondition", [&] { parse_condition(d, value, scope, a.precondition); });
      } else if (key.key == ":effect") {
        once(seen_effect);
        const Scope scope{&a.parameters, &d.constants, "constant"};
        with_context("in effect", [&] { parse_effect(d, value, scope, a.effect); });
      } else {
        throw ParseError(key.where, "unknown action keyword '" + key.text +
                                        "' (expected :parameters, :precondition or :effect)");
      }
    }
    return a;
  });
}

// "(define (<kind> NAME) ...)": returns NAME and checks the frame.
std::string parse_header(const SExpr& top, const std::string& kind) {
  expect_head(top, "define", "a definition");
  if (top.items.size() < 2) throw ParseError(top.end, "expected '(" + kind + " NAME)' after 'define'");
  const SExpr& h = expect_list(top.items[1], "'(" + kind + " NAME)'");
  expect_head(h, kind, "a header");
  if (h.items.size() != 2) throw ParseError(h.where, "expected '(" + kind + " NAME)'");
  return expect_name(h.items[1], "a " + kind + " name");
}

const SExpr& expect_section(const SExpr& e) {
  expect_list(e, "a section such as '(:predicates ...)'");
  if (e.items.empty() || !e.items[0].is_word() || e.items[0].text.empty() || e.items[0].text[0] != ':')
    throw ParseError(e.where, "expected a section such as '(:predicates ...)'");
  return e;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open PDDL file '" + path.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read PDDL file '" + path.string() + "'");
  return ss.str();
}

}  // namespace

bool Domain::has_requirement(std::string_view r) const {
  return std::find(requirements.begin(), requirements.end(), r) != requirements.end();
}
int Domain::find_type(std::string_view n) const { return find_named(types, n); }
int Domain::find_predicate(std::string_view n) const { return find_named(predicates, n); }
int Domain::find_constant(std::string_view n) const { return find_named(constants, n); }
int Domain::find_action(std::string_view n) const { return find_named(actions, n); }
bool Domain::is_subtype(int type, int ancestor) const {
  for (std::size_t steps = 0; type >= 0 && steps <= types.size(); ++steps) {
    if (type == ancestor) return true;
    type = types[static_cast<std::size_t>(type)].parent;
  }
  return false;
}
int Problem::find_object(std::string_view n) const { return find_named(objects, n); }

Domain parse_domain(std::string_view text, const std::string& file) {
  const SExpr top = read_sexpr(text, file);
  Domain d;
  d.types.push_back({"object", -1});
  d.name = parse_header(top, "domain");
  // Each section may appear once, in PDDL's order, so every name is declared before it is used.
  const std::vector<std::string> order = {":requirements", ":types", ":constants", ":predicates", ":action"};
  std::size_t next = 0;
  for (std::size_t i = 2; i < top.items.size(); ++i) {
    const SExpr& s = expect_section(top.items[i]);
    const SExpr& key = s.items[0];
    const auto it = std::find(order.begin(), order.end(), key.key);
    if (it == order.end())
      throw ParseError(key.where, "unsupported section '" + key.text +
                                      "' (supported: :requirements, :types, :constants, :predicates, :action)");
    const std::size_t rank = static_cast<std::size_t>(it - order.begin());
    if (rank < next)
      throw ParseError(key.where, "section '" + key.text + "' is repeated or out of order (expected :requirements, "
                                                           ":types, :constants, :predicates, then actions)");
    next = key.key == ":action" ? rank : rank + 1;
    if (key.key == ":requirements") {
      with_context("in :requirements", [&] { parse_requirements(s, d.requirements); });
      continue;
    }
    if (d.requirements.empty()) d.requirements = {":strips"};
    if (key.key == ":types") {
      with_context("in :types", [&] { parse_types(d, s); });
    } else if (key.key == ":constants") {
      d.constants = with_context("in :constants", [&] { return parse_objects(d, s, {}, "constant"); });
    } else if (key.key == ":predicates") {
      with_context("in :predicates", [&] { parse_predicates(d, s); });
    } else {
      d.actions.push_back(parse_action(d, s));
    }
  }
  if (d.requirements.empty()) d.requirements = {":strips"};
  return d;
}

Problem parse_problem(std::string_view text, const Domain& domain, const std::string& file) {
  const SExpr top = read_sexpr(text, file);
  Problem p;
  p.name = parse_header(top, "problem");
  if (top.items.size() < 3) throw ParseError(top.end, "expected '(:domain NAME)' after the problem header");
  const SExpr& dom = expect_list(top.items[2], "'(:domain NAME)'");
  expect_head(dom, ":domain", "the domain reference");
  if (dom.items.size() != 2) throw ParseError(dom.where, "expected '(:domain NAME)'");
  p.domain_name = expect_name(dom.items[1], "a domain name");
  if (!iequals(p.domain_name, domain.name))
    throw ParseError(dom.items[1].where, "problem is for domain '" + p.domain_name + "' but the domain is '" +
                                             domain.name + "'");
  p.objects = domain.constants;
  const std::vector<std::string> order = {":requirements", ":objects", ":init", ":goal"};
  std::size_t next = 0;
  bool seen_init = false;
  for (std::size_t i = 3; i < top.items.size(); ++i) {
    const SExpr& s = expect_section(top.items[i]);
    const SExpr& key = s.items[0];
    const auto it = std::find(order.begin(), order.end(), key.key);
    if (it == order.end())
      throw ParseError(key.where, "unsupported section '" + key.text +
                                      "' (supported: :requirements, :objects, :init, :goal)");
    const std::size_t rank = static_cast<std::size_t>(it - order.begin());
    if (rank < next)
      throw ParseError(key.where, "section '" + key.text +
                                      "' is repeated or out of order (expected :objects, :init, then :goal)");
    next = rank + 1;
    if (key.key == ":requirements") {
      std::vector<std::string> reqs;
      with_context("in :requirements", [&] { parse_requirements(s, reqs); });
      for (std::size_t k = 1; k < s.items.size(); ++k)
        if (!domain.has_requirement(s.items[k].key))
          throw ParseError(s.items[k].where, "requirement '" + s.items[k].text + "' is not declared by the domain");
    } else if (key.key == ":objects") {
      p.objects = with_context("in :objects", [&] { return parse_objects(domain, s, p.objects, "object"); });
    } else if (key.key == ":init") {
      seen_init = true;
      with_context("in :init", [&] {
        const Scope scope{nullptr, &p.objects, "object"};
        for (std::size_t k = 1; k < s.items.size(); ++k) {
          const SExpr& a = s.items[k];
          if (a.is_form("not"))
            throw ParseError(a.where, "negative literals are not allowed in :init (closed world: leave the atom out)");
          if (a.is_form("=")) throw ParseError(a.where, "'=' is not allowed in :init");
          const Literal lit = parse_atom(domain, a, scope);
          GroundAtom g{lit.predicate, {}};
          for (const Term& t : lit.args) g.objects.push_back(t.index);
          p.init.push_back(std::move(g));
        }
      });
    } else {
      if (s.items.size() != 2) throw ParseError(key.where, "expected '(:goal CONDITION)'");
      p.has_goal = true;
      with_context("in :goal", [&] {
        const Scope scope{nullptr, &p.objects, "object"};
        parse_condition(domain, s.items[1], scope, p.goal);
      });
    }
  }
  if (!seen_init) throw ParseError(top.end, "missing '(:init ...)' section");
  return p;
}

Domain load_domain(const std::filesystem::path& path) { return parse_domain(read_file(path), path.string()); }

Problem load_problem(const std::filesystem::path& path, const Domain& domain) {
  return parse_problem(read_file(path), domain, path.string());
}

Literal parse_ground_literal(std::string_view text, const Domain& domain, const Problem& problem,
                             const std::string& source) {
  const SExpr e = read_sexpr(text, source);
  const Scope scope{nullptr, &problem.objects, "object"};
  std::vector<Literal> out;
  parse_condition(domain, e, scope, out);
  if (out.size() != 1 || e.is_form("and"))
    throw ParseError(e.where, "expected one literal '(P args...)' or '(not (P args...))'");
  return out[0];
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

}  // namespace lsp::planner::pddl
