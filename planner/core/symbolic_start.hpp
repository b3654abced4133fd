#pragma once
// The symbolic start from the poses: which atoms of a domain's start follow from the geometry
// (Reachable, OnTable, AtWall, AtEdge, AfterFlip, ...) is data, `models/domains/<d>/start.json`, one
// entry per ground atom naming a geometric test; the tests (reach, resting on the table, flush with
// the wall, over the edge, on a side) are registered here by name. Atoms the file does not list keep
// their value from problem.pddl's :init.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planner/core/geometry.hpp"
#include "planner/pddl/task.hpp"

namespace lsp::planner {

/// One derived atom: its test, and which configuration part the test looks at.
struct StartAtom {
  /// Ground atom as in PDDL, "(Reachable o)".
  std::string atom;
  int index = -1;
  /// Test name (start_tests()).
  std::string test;
  /// "object" or "tool" (within_reach only).
  std::string part = "object";
};

/// What a domain's start.json says; empty when the domain has none (then nothing is derived).
struct StartRules {
  std::vector<StartAtom> atoms;
  bool empty() const { return atoms.empty(); }
};

/// A derived atom: whether it holds and why, with the numbers ("object 0.906 m from the base; reach 0.7 m").
struct StartFact {
  std::string atom;
  bool holds = false;
  std::string reason;
};

/// The names of the registered tests: within_reach, resting_on_table, flush_with_wall, overhangs_edge, on_a_side.
std::vector<std::string> start_tests();

/// Reads start.json; `task` checks the atoms, `geometry` that each test applies to the domain (a wall
/// for flush_with_wall, an edge for overhangs_edge, a tool for part "tool"). Throws
/// std::invalid_argument naming the file, the entry and the allowed values.
StartRules parse_start_rules(const nlohmann::json& j, const pddl::Task& task, const DomainGeometry& geometry,
                             const std::string& source = "start.json");
StartRules load_start_rules(const std::filesystem::path& path, const pddl::Task& task, const DomainGeometry& geometry);

/// Evaluates every rule at configuration x (geometry.dims() entries). Poses within the domain's
/// success_error (m / rad) of a condition's boundary count as meeting it: that is the planner's own
/// "same pose" tolerance.
std::vector<StartFact> derive_start_facts(const StartRules& rules, const DomainGeometry& geometry, const Eigen::VectorXd& x);

/// `base` (problem.pddl's :init) with every derived atom set to its fact.
pddl::SymbolicState apply_start_facts(const StartRules& rules, const std::vector<StartFact>& facts, pddl::SymbolicState base);

}  // namespace lsp::planner
