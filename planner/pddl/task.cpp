#include "planner/pddl/task.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace lsp::planner::pddl {

namespace {

std::string atom_text(const Domain& d, const Problem& p, int predicate, const std::vector<int>& objects) {
  std::string s = "(" + d.predicates[static_cast<std::size_t>(predicate)].name;
  for (int o : objects) s += " " + p.objects[static_cast<std::size_t>(o)].name;
  return s + ")";
}

// Objects whose type fits each parameter, in object order.
std::vector<std::vector<int>> candidates(const Domain& d, const Problem& p, const std::vector<TypedName>& params) {
  std::vector<std::vector<int>> out(params.size());
  for (std::size_t i = 0; i < params.size(); ++i)
    for (std::size_t o = 0; o < p.objects.size(); ++o)
      if (d.is_subtype(p.objects[o].type, params[i].type)) out[i].push_back(static_cast<int>(o));
  return out;
}

// Calls f(binding) for every element of the product of the candidate lists (odometer order).
template <class F>
void for_each_binding(const std::vector<std::vector<int>>& cand, F&& f) {
  for (const auto& c : cand)
    if (c.empty()) return;
  std::vector<std::size_t> digit(cand.size(), 0);
  std::vector<int> binding(cand.size());
  while (true) {
    for (std::size_t i = 0; i < cand.size(); ++i) binding[i] = cand[i][digit[i]];
    f(binding);
    std::size_t k = cand.size();
    while (k > 0) {
      --k;
      if (++digit[k] < cand[k].size()) break;
      digit[k] = 0;
      if (k == 0) return;
    }
    if (cand.empty()) return;
  }
}

int resolve(const Term& t, const std::vector<int>& binding) {
  return t.kind == Term::Kind::parameter ? binding[static_cast<std::size_t>(t.index)] : t.index;
}

// Adds the ground literals to (positive, negative); false if a static equality fails.
bool ground_literals(const Task& task, const std::vector<Literal>& lits, const std::vector<int>& binding,
                     AtomSet& positive, AtomSet& negative) {
  std::vector<int> objects;
  for (const Literal& l : lits) {
    if (l.equality) {
      const bool same = resolve(l.args[0], binding) == resolve(l.args[1], binding);
      if (same == l.negated) return false;
      continue;
    }
    objects.clear();
    for (const Term& t : l.args) objects.push_back(resolve(t, binding));
    const int a = task.find_atom(l.predicate, objects);
    // Argument types are checked by the parser, so every literal names an existing atom.
    if (a < 0) throw std::logic_error("grounding: atom outside the task's atoms");
    (l.negated ? negative : positive).set(static_cast<std::size_t>(a));
  }
  return true;
}

}  // namespace

int Task::find_atom(int predicate, const std::vector<int>& objects) const {
  if (predicate < 0 || static_cast<std::size_t>(predicate) >= layout.size()) return -1;
  const PredicateLayout& l = layout[static_cast<std::size_t>(predicate)];
  if (objects.size() != l.position.size()) return -1;
  std::size_t index = l.offset;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i] < 0 || static_cast<std::size_t>(objects[i]) >= l.position[i].size()) return -1;
    const int pos = l.position[i][static_cast<std::size_t>(objects[i])];
    if (pos < 0) return -1;
    index += static_cast<std::size_t>(pos) * l.stride[i];
  }
  return static_cast<int>(index);
}

int Task::find_operator(std::string_view name) const {
  for (std::size_t i = 0; i < operators.size(); ++i)
    if (iequals(operators[i].name, name)) return static_cast<int>(i);
  return -1;
}

SymbolicState Task::state_from_atoms(const std::vector<std::string>& atom_texts, const std::string& source) const {
  SymbolicState s = empty_state();
  for (std::size_t i = 0; i < atom_texts.size(); ++i) {
    const std::string where = source + "[" + std::to_string(i) + "]";
    const Literal l = parse_ground_literal(atom_texts[i], domain, problem, where);
    if (l.negated || l.equality)
      throw ParseError({where, 1, 1}, "a state lists the atoms that hold: expected '(P args...)', got '" +
                                          atom_texts[i] + "'");
    std::vector<int> objects;
    for (const Term& t : l.args) objects.push_back(t.index);
    s.set(static_cast<std::size_t>(find_atom(l.predicate, objects)));
  }
  return s;
}

Goal Task::goal_from_literals(const std::vector<std::string>& literal_texts, const std::string& source) const {
  std::vector<Literal> lits;
  for (std::size_t i = 0; i < literal_texts.size(); ++i)
    lits.push_back(parse_ground_literal(literal_texts[i], domain, problem, source + "[" + std::to_string(i) + "]"));
  Goal g{empty_state(), empty_state(), true};
  g.satisfiable = ground_literals(*this, lits, {}, g.positive, g.negative) && !g.positive.intersects(g.negative);
  return g;
}

std::vector<std::string> Task::describe(const SymbolicState& s) const {
  std::vector<std::string> out;
  for (std::size_t a : s.atoms()) out.push_back(atom_names[a]);
  return out;
}

std::vector<int> Task::applicable_operators(const SymbolicState& s) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < operators.size(); ++i)
    if (applicable(s, operators[i])) out.push_back(static_cast<int>(i));
  return out;
}

Task ground(const Domain& domain, const Problem& problem, const GroundingOptions& options) {
  bool constants_first = problem.objects.size() >= domain.constants.size();
  for (std::size_t i = 0; constants_first && i < domain.constants.size(); ++i)
    constants_first = problem.objects[i].name == domain.constants[i].name;
  if (!constants_first)
    throw std::invalid_argument("grounding: problem '" + problem.name + "' does not start with the " +
                                std::to_string(domain.constants.size()) + " constants of domain '" + domain.name +
                                "' (build problems with parse_problem)");
  Task task;
  task.domain = domain;
  task.problem = problem;

  std::size_t offset = 0;
  for (std::size_t p = 0; p < domain.predicates.size(); ++p) {
    const auto cand = candidates(domain, problem, domain.predicates[p].parameters);
    Task::PredicateLayout l;
    l.offset = offset;
    std::size_t size = 1;
    l.stride.assign(cand.size(), 0);
    for (std::size_t i = cand.size(); i-- > 0;) {
      l.stride[i] = size;
      size *= cand[i].size();
      if (size > options.max_atoms)
        throw std::length_error("grounding: predicate '" + domain.predicates[p].name + "' has more than " +
                                std::to_string(options.max_atoms) + " ground atoms (GroundingOptions::max_atoms)");
    }
    for (const auto& c : cand) {
      std::vector<int> pos(problem.objects.size(), -1);
      for (std::size_t k = 0; k < c.size(); ++k) pos[static_cast<std::size_t>(c[k])] = static_cast<int>(k);
      l.position.push_back(std::move(pos));
    }
    task.layout.push_back(std::move(l));
    for_each_binding(cand, [&](const std::vector<int>& objects) {
      task.atoms.push_back({static_cast<int>(p), objects});
      task.atom_names.push_back(atom_text(domain, problem, static_cast<int>(p), objects));
    });
    offset += size;  // the product of the candidate counts: 1 without parameters, 0 if a type is empty
    if (offset > options.max_atoms)
      throw std::length_error("grounding: more than " + std::to_string(options.max_atoms) +
                              " ground atoms (GroundingOptions::max_atoms)");
  }
  const std::size_t n = task.atoms.size();

  task.init = task.empty_state();
  for (const GroundAtom& a : problem.init) task.init.set(static_cast<std::size_t>(task.find_atom(a.predicate, a.objects)));

  if (problem.has_goal) {
    Goal g{task.empty_state(), task.empty_state(), true};
    g.satisfiable = ground_literals(task, problem.goal, {}, g.positive, g.negative) && !g.positive.intersects(g.negative);
    task.goal = std::move(g);
  }

  for (std::size_t a = 0; a < domain.actions.size(); ++a) {
    const Action& act = domain.actions[a];
    const std::size_t first = task.operators.size();
    for_each_binding(candidates(domain, problem, act.parameters), [&](const std::vector<int>& binding) {
      GroundOperator op;
      op.action = static_cast<int>(a);
      op.action_name = act.name;
      op.arguments = binding;
      op.pre_positive = op.pre_negative = op.add = op.del = AtomSet(n);
      if (!ground_literals(task, act.precondition, binding, op.pre_positive, op.pre_negative)) return;
      if (op.pre_positive.intersects(op.pre_negative)) return;
      ground_literals(task, act.effect, binding, op.add, op.del);
      if (task.operators.size() >= options.max_operators)
        throw std::length_error("grounding: more than " + std::to_string(options.max_operators) +
                                " ground operators (GroundingOptions::max_operators)");
      task.operators.push_back(std::move(op));
    });
    const bool single = task.operators.size() - first == 1;
    for (std::size_t i = first; i < task.operators.size(); ++i) {
      GroundOperator& op = task.operators[i];
      op.name = act.name;
      if (single) continue;
      op.name += "(";
      for (std::size_t k = 0; k < op.arguments.size(); ++k)
        op.name += (k ? "," : "") + problem.objects[static_cast<std::size_t>(op.arguments[k])].name;
      op.name += ")";
    }
  }
  return task;
}

Task load_task(const std::filesystem::path& dir, const GroundingOptions& options) {
  const Domain d = load_domain(dir / "domain.pddl");
  const Problem p = load_problem(dir / "problem.pddl", d);
  return ground(d, p, options);
}

std::string skill_of(std::string_view action_name) {
  return std::string(action_name.substr(0, action_name.find('_')));
}

std::vector<std::string> find_domains(const std::filesystem::path& root) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec))
    throw std::runtime_error("domains directory '" + root.string() + "' does not exist or is not a directory");
  std::vector<std::string> out;
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    if (std::filesystem::is_regular_file(entry.path() / "domain.pddl") &&
        std::filesystem::is_regular_file(entry.path() / "problem.pddl"))
      out.push_back(entry.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool applicable(const SymbolicState& s, const GroundOperator& op) {
  return s.contains_all(op.pre_positive) && !s.intersects(op.pre_negative);
}

SymbolicState succ(const SymbolicState& s, const GroundOperator& op) {
  if (!applicable(s, op)) throw std::invalid_argument("succ: operator '" + op.name + "' is not applicable in this state");
  return s.minus_plus(op.del, op.add);
}

bool satisfies(const SymbolicState& s, const Goal& goal) {
  return goal.satisfiable && s.contains_all(goal.positive) && !s.intersects(goal.negative);
}

}  // namespace lsp::planner::pddl
