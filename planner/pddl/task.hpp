#pragma once
// Task: a Domain and Problem grounded into STRIPS form — all type-consistent ground atoms, ground
// operators with precondition/effect bitmasks, the initial state and the optional symbolic goal.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planner/pddl/atom_set.hpp"
#include "planner/pddl/domain.hpp"

namespace lsp::planner::pddl {

struct GroundOperator {
  /// The lifted action's name if it has a single ground instantiation ("push_wall"), else the
  /// action name with its arguments ("pick_edge(o,r)"). Unique within a task.
  std::string name;
  /// Index into Domain::actions and the lifted action name: the planner maps this to a skill.
  int action = -1;
  std::string action_name;
  /// Object indices (into Problem::objects) bound to the action's parameters, in order.
  std::vector<int> arguments;
  AtomSet pre_positive;
  AtomSet pre_negative;
  AtomSet add;
  AtomSet del;
};

/// A conjunction of ground literals: these atoms hold and those do not.
struct Goal {
  AtomSet positive;
  AtomSet negative;
  /// False when a ground equality in the goal is false or the goal contradicts itself.
  bool satisfiable = true;
};

/// Bounds that protect against grounding blow-up on large inputs.
struct GroundingOptions {
  /// Maximum number of ground atoms; valid range >= 1.
  std::size_t max_atoms = std::size_t{1} << 22;
  /// Maximum number of ground operators; valid range >= 1.
  std::size_t max_operators = std::size_t{1} << 22;
};

struct Task {
  Domain domain;
  Problem problem;
  /// Ground atoms; an atom's index is its bit in every AtomSet of this task.
  std::vector<GroundAtom> atoms;
  /// "(AtWall o)": predicate and object names as declared.
  std::vector<std::string> atom_names;
  std::vector<GroundOperator> operators;
  SymbolicState init;
  /// The problem's :goal, if it has one (LSP ignores it; a STAP-style search needs it).
  std::optional<Goal> goal;

  std::size_t num_atoms() const { return atoms.size(); }
  /// Index of the atom predicate(objects), or -1 if it is not a ground atom of this task.
  int find_atom(int predicate, const std::vector<int>& objects) const;
  /// Index of the ground operator with this name (case-insensitive), or -1.
  int find_operator(std::string_view name) const;
  /// The empty state over this task's atoms.
  SymbolicState empty_state() const { return SymbolicState(atoms.size()); }

  /// A state from atom texts such as "(AtWall o)"; `source` names the input in errors
  /// ("symbolic_init"), throws ParseError naming the entry.
  SymbolicState state_from_atoms(const std::vector<std::string>& atom_texts, const std::string& source) const;
  /// A goal from literal texts such as "(InHand o)" or "(not (AtWall o))"; throws ParseError.
  Goal goal_from_literals(const std::vector<std::string>& literal_texts, const std::string& source) const;
  /// The names of the atoms that hold in `s`.
  std::vector<std::string> describe(const SymbolicState& s) const;
  /// Indices of the operators applicable in `s`, ascending.
  std::vector<int> applicable_operators(const SymbolicState& s) const;

  // Per predicate: first atom index, and per parameter the position of each object in that
  // parameter's candidate list (-1 if its type does not fit) with the mixed-radix stride.
  struct PredicateLayout {
    std::size_t offset = 0;
    std::vector<std::vector<int>> position;
    std::vector<std::size_t> stride;
  };
  std::vector<PredicateLayout> layout;
};

/// Grounds every type-consistent instantiation of every action; instantiations whose static
/// equalities fail or whose preconditions contradict themselves are dropped. Throws
/// std::length_error if `options` bounds are exceeded, std::invalid_argument if the problem's
/// objects do not start with the domain's constants.
Task ground(const Domain& domain, const Problem& problem, const GroundingOptions& options = {});

/// Loads `<dir>/domain.pddl` and `<dir>/problem.pddl` and grounds them.
Task load_task(const std::filesystem::path& dir, const GroundingOptions& options = {});

/// The skill policy an operator runs: its action name up to the first '_' (place_toolmove runs place,
/// pivot runs pivot), the paper's naming convention for Table IV.
std::string skill_of(std::string_view action_name);

/// Names of the subdirectories of `root` holding both domain.pddl and problem.pddl, sorted (e.g.
/// models/domains -> {"npm", "pm", "ppm"}). Throws std::runtime_error if root is not a directory.
std::vector<std::string> find_domains(const std::filesystem::path& root);

/// Whether op's preconditions hold in s.
bool applicable(const SymbolicState& s, const GroundOperator& op);
/// The successor (delete, then add). Throws std::invalid_argument naming the operator if it is not
/// applicable in s: a search must never step through a failed precondition.
SymbolicState succ(const SymbolicState& s, const GroundOperator& op);
/// Whether s satisfies the goal.
bool satisfies(const SymbolicState& s, const Goal& goal);

}  // namespace lsp::planner::pddl
