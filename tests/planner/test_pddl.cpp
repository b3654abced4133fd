// PDDL parser, grounding and the three paper domains (NPM, PPM, PM): located errors for malformed
// input, Table IV operators checked against an independent spec over every state, and the goal-
// reaching skeletons of bounded length.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <unordered_set>
#include <vector>

#include "planner/pddl/domain.hpp"
#include "planner/pddl/task.hpp"

namespace pddl = lsp::planner::pddl;

namespace {

const std::filesystem::path domains_dir = LSP_DOMAINS_DIR;

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// "line L, col C" of the first occurrence of `needle` on 1-based line `line`: the expected
// location is derived from the text itself, so an error must point exactly at that token.
std::string position(const std::vector<std::string>& lines, int line, const std::string& needle) {
  const std::size_t col = lines[static_cast<std::size_t>(line - 1)].find(needle);
  REQUIRE(col != std::string::npos);
  return "line " + std::to_string(line) + ", col " + std::to_string(col + 1);
}

std::string at(const std::vector<std::string>& lines, int line, const std::string& needle) {
  return "[" + position(lines, line, needle) + "]";
}

std::vector<std::string> replaced(std::vector<std::string> lines, int line, const std::string& text) {
  lines[static_cast<std::size_t>(line - 1)] = text;
  return lines;
}

// A small domain that uses every supported feature; tests break one line at a time.
const std::vector<std::string> test_domain = {
    "(define (domain t)",                                                                   // 1
    "  (:requirements :strips :typing :negative-preconditions :equality)",                 // 2
    "  (:types box - thing thing robot)",                                                   // 3
    "  (:constants wall - object)",                                                         // 4
    "  (:predicates (AtWall ?o - box) (Near ?a - box ?b - thing) (HandEmpty ?r - robot))",  // 5
    "  (:action pivot ; a comment (with parentheses) is ignored",                           // 6
    "    :parameters (?o - box ?p - box ?r - robot)",                                       // 7
    "    :precondition (and (AtWall ?o) (not (= ?o ?p)) (HandEmpty ?r))",                   // 8
    "    :effect (and (not (AtWall ?o)) (Near ?o ?p))))",                                   // 9
};

const std::vector<std::string> test_problem = {
    "(define (problem p)",                            // 1
    "  (:domain t)",                                  // 2
    "  (:objects b1 b2 - box r - robot)",             // 3
    "  (:init (AtWall b1) (HandEmpty r))",            // 4
    "  (:goal (and (Near b1 b2) (not (AtWall b2)))))",  // 5
};

pddl::Domain test_domain_parsed() { return pddl::parse_domain(join(test_domain), "t.pddl"); }

std::string domain_error(const std::vector<std::string>& lines) {
  try {
    pddl::parse_domain(join(lines), "t.pddl");
  } catch (const pddl::ParseError& e) {
    return e.what();
  }
  return "no error";
}

std::string problem_error(const std::vector<std::string>& lines) {
  const pddl::Domain d = test_domain_parsed();
  try {
    pddl::parse_problem(join(lines), d, "p.pddl");
  } catch (const pddl::ParseError& e) {
    return e.what();
  }
  return "no error";
}

std::set<std::string> names(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

std::set<std::string> operator_names(const pddl::Task& t) {
  std::set<std::string> s;
  for (const auto& op : t.operators) s.insert(op.name);
  return s;
}

}  // namespace

TEST_CASE("the test domain parses with types, constants, equality and comments", "[pddl]") {
  const pddl::Domain d = test_domain_parsed();
  CHECK(d.name == "t");
  CHECK(d.requirements == std::vector<std::string>{":strips", ":typing", ":negative-preconditions", ":equality"});
  REQUIRE(d.types.size() == 4);  // object, box, thing, robot
  CHECK(d.is_subtype(d.find_type("box"), d.find_type("thing")));
  CHECK(d.is_subtype(d.find_type("box"), 0));
  CHECK_FALSE(d.is_subtype(d.find_type("robot"), d.find_type("thing")));
  CHECK(d.find_constant("WALL") == 0);
  REQUIRE(d.actions.size() == 1);
  const pddl::Action& a = d.actions[0];
  CHECK(a.parameters.size() == 3);
  REQUIRE(a.precondition.size() == 3);
  CHECK(a.precondition[1].equality);
  CHECK(a.precondition[1].negated);
  REQUIRE(a.effect.size() == 2);
  CHECK(a.effect[0].negated);

  const pddl::Problem p = pddl::parse_problem(join(test_problem), d, "p.pddl");
  CHECK(p.objects.size() == 4);  // the constant wall, then b1 b2 r
  CHECK(p.init.size() == 2);
  CHECK(p.has_goal);
  CHECK(p.goal.size() == 2);

  // Atoms: AtWall over {b1,b2} = 2, Near over {b1,b2} x {b1,b2} (wall is not a thing) = 4,
  // HandEmpty over {r} = 1. Operators: pivot over {b1,b2}^2 x {r} = 4, minus 2 with ?o = ?p.
  const pddl::Task t = pddl::ground(d, p);
  CHECK(t.num_atoms() == 7);
  CHECK(operator_names(t) == std::set<std::string>{"pivot(b1,b2,r)", "pivot(b2,b1,r)"});
  CHECK(names(t.describe(t.init)) == std::set<std::string>{"(AtWall b1)", "(HandEmpty r)"});
  REQUIRE(t.goal);
  CHECK_FALSE(pddl::satisfies(t.init, *t.goal));
  const pddl::GroundOperator& op = t.operators[static_cast<std::size_t>(t.find_operator("PIVOT(b1,b2,r)"))];
  CHECK(op.action_name == "pivot");
  const pddl::SymbolicState next = pddl::succ(t.init, op);
  CHECK(names(t.describe(next)) == std::set<std::string>{"(Near b1 b2)", "(HandEmpty r)"});
  CHECK(pddl::satisfies(next, *t.goal));
  CHECK_FALSE(pddl::applicable(next, op));
}

TEST_CASE("identifiers are case-insensitive", "[pddl]") {
  const auto lines = replaced(test_domain, 8, "    :PRECONDITION (AND (ATWALL ?O) (Not (= ?o ?P)) (handempty ?R))");
  const pddl::Domain d = pddl::parse_domain(join(lines), "t.pddl");
  const pddl::Domain ref = test_domain_parsed();
  REQUIRE(d.actions[0].precondition.size() == ref.actions[0].precondition.size());
  for (std::size_t i = 0; i < ref.actions[0].precondition.size(); ++i) {
    CHECK(d.actions[0].precondition[i].predicate == ref.actions[0].precondition[i].predicate);
    CHECK(d.actions[0].precondition[i].args == ref.actions[0].precondition[i].args);
  }
}

TEST_CASE("malformed domains give located errors with their context", "[pddl]") {
  SECTION("unknown predicate, with the chain of enclosing constructs") {
    const auto lines = replaced(test_domain, 8, "    :precondition (and (AtWal ?o) (HandEmpty ?r))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 8, "AtWal") +
                                     " in action pivot: in precondition: unknown predicate 'AtWal'");
    // The same location counted by hand: line 8, "(AtWal" opens at column 24, its name at 25.
    CHECK(domain_error(lines).rfind("t.pddl [line 8, col 25]", 0) == 0);
  }
  SECTION("unknown requirement") {
    const auto lines = replaced(test_domain, 2, "  (:requirements :strips :adl)");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 2, ":adl") +
                                     " in :requirements: unsupported requirement ':adl' (supported: :strips, "
                                     ":typing, :negative-preconditions, :equality)");
  }
  SECTION("unknown type of a parameter") {
    const auto lines = replaced(test_domain, 7, "    :parameters (?o - crate ?p - box ?r - robot)");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 7, "crate") +
                                     " in action pivot: in parameters: unknown type 'crate'");
  }
  SECTION("unknown parent type") {
    const auto lines = replaced(test_domain, 3, "  (:types box - thing robot)");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 3, "thing") + " in :types: unknown type 'thing'");
  }
  SECTION("wrong arity") {
    const auto lines = replaced(test_domain, 9, "    :effect (and (not (AtWall ?o ?p)) (Near ?o ?p))))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 9, "AtWall") +
                                     " in action pivot: in effect: wrong number of arguments for predicate "
                                     "'AtWall': expected 1, got 2");
  }
  SECTION("undeclared variable") {
    const auto lines = replaced(test_domain, 9, "    :effect (and (not (AtWall ?x)) (Near ?o ?p))))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 9, "?x") +
                                     " in action pivot: in effect: undeclared variable '?x'");
  }
  SECTION("undeclared constant") {
    const auto lines = replaced(test_domain, 9, "    :effect (and (not (AtWall ?o)) (Near ?o box7))))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 9, "box7") +
                                     " in action pivot: in effect: undeclared constant 'box7'");
  }
  SECTION("argument of the wrong type") {
    const auto lines = replaced(test_domain, 8, "    :precondition (and (AtWall ?r))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 8, "?r") +
                                     " in action pivot: in precondition: argument '?r' of type 'robot' does not "
                                     "fit parameter ?o - box of predicate 'AtWall'");
  }
  SECTION("a negative precondition without :negative-preconditions") {
    auto lines = replaced(test_domain, 2, "  (:requirements :strips :typing :equality)");
    lines = replaced(lines, 8, "    :precondition (not (AtWall ?o))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 8, "not") +
                                     " in action pivot: in precondition: a negative condition needs the "
                                     "requirement :negative-preconditions in the domain's :requirements");
  }
  SECTION("equality without :equality") {
    const auto lines = replaced(test_domain, 2, "  (:requirements :strips :typing :negative-preconditions)");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 8, "=") +
                                     " in action pivot: in precondition: '=' needs the requirement :equality in "
                                     "the domain's :requirements");
  }
  SECTION("duplicate predicate") {
    const auto lines = replaced(test_domain, 5, "  (:predicates (AtWall ?o - box) (atwall ?b - box))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 5, "atwall") +
                                     " in :predicates: duplicate predicate 'atwall'");
  }
  SECTION("extra closing parenthesis") {
    const auto lines = replaced(test_domain, 9, "    :effect (and (not (AtWall ?o)) (Near ?o ?p)))))");
    // The stray ')' is the last character of line 9.
    CHECK(domain_error(lines) == "t.pddl [line 9, col " + std::to_string(lines[8].size()) +
                                     "] unbalanced parentheses: ')' without a matching '('");
  }
  SECTION("missing closing parenthesis: unexpected end of file") {
    const auto lines = replaced(test_domain, 9, "    :effect (and (not (AtWall ?o)) (Near ?o ?p)))");
    // The text ends with a newline after line 9, so the end of file is line 10, column 1; the one
    // list left open is the (define at line 1, column 1.
    CHECK(domain_error(lines) == "t.pddl [line 10, col 1] unexpected end of file: '(' opened at line 1, col 1 is "
                                 "never closed");
  }
  SECTION("file cut inside an action: the innermost open list is named") {
    const std::vector<std::string> lines(test_domain.begin(), test_domain.begin() + 7);
    // Lines 1..7 and their newlines: the end of file is line 8, column 1.
    CHECK(domain_error(lines) == "t.pddl [line 8, col 1] unexpected end of file: '(' opened at " +
                                     position(lines, 6, "(:action") + " is never closed");
  }
  SECTION("empty file") {
    CHECK(domain_error({"; nothing but a comment"}) ==
          "t.pddl [line 2, col 1] unexpected end of file: expected '(define'");
  }
  SECTION("unsupported section") {
    const auto lines = replaced(test_domain, 4, "  (:functions (cost))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 4, ":functions") +
                                     " unsupported section ':functions' (supported: :requirements, :types, "
                                     ":constants, :predicates, :action)");
  }
  SECTION("unsupported condition") {
    const auto lines = replaced(test_domain, 8, "    :precondition (or (AtWall ?o) (HandEmpty ?r))");
    CHECK(domain_error(lines) == "t.pddl " + at(lines, 8, "or") +
                                     " in action pivot: in precondition: unsupported condition 'or' (supported: "
                                     "and, not, =, atoms)");
  }
}

TEST_CASE("malformed problems give located errors", "[pddl]") {
  SECTION("undeclared object in :init") {
    const auto lines = replaced(test_problem, 4, "  (:init (AtWall b3) (HandEmpty r))");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 4, "b3") + " in :init: undeclared object 'b3'");
  }
  SECTION("unknown object type") {
    const auto lines = replaced(test_problem, 3, "  (:objects b1 b2 - crate r - robot)");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 3, "crate") + " in :objects: unknown type 'crate'");
  }
  SECTION("wrong arity in the goal") {
    const auto lines = replaced(test_problem, 5, "  (:goal (and (Near b1) (not (AtWall b2)))))");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 5, "Near") +
                                      " in :goal: wrong number of arguments for predicate 'Near': expected 2, got 1");
  }
  SECTION("a variable in the goal") {
    const auto lines = replaced(test_problem, 5, "  (:goal (and (Near b1 ?x))))");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 5, "?x") + " in :goal: undeclared variable '?x'");
  }
  SECTION("negative literal in :init") {
    const auto lines = replaced(test_problem, 4, "  (:init (AtWall b1) (not (HandEmpty r)))");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 4, "(not") +
                                      " in :init: negative literals are not allowed in :init (closed world: leave "
                                      "the atom out)");
  }
  SECTION("problem for another domain") {
    const auto lines = replaced(test_problem, 2, "  (:domain npm)");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 2, "npm") +
                                      " problem is for domain 'npm' but the domain is 't'");
  }
  SECTION("object declared twice") {
    const auto lines = replaced(test_problem, 3, "  (:objects b1 b2 - box B1 - robot)");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 3, "B1") + " in :objects: duplicate object 'B1'");
  }
  SECTION("object clashing with a domain constant") {
    const auto lines = replaced(test_problem, 3, "  (:objects b1 b2 - box r - robot wall)");
    CHECK(problem_error(lines) == "p.pddl " + at(lines, 3, "wall") + " in :objects: duplicate object 'wall'");
  }
  SECTION("missing :init") {
    const std::vector<std::string> lines = {"(define (problem p)", "  (:domain t)", "  (:objects b1 - box))"};
    // Located at the definition's closing ')', the last character of line 3.
    CHECK(problem_error(lines) == "p.pddl [line 3, col " + std::to_string(lines[2].size()) +
                                      "] missing '(:init ...)' section");
  }
}

TEST_CASE("unreadable files are named; file errors carry the path", "[pddl]") {
  std::mt19937_64 rng(20240611);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("lsp_test_pddl_" + std::to_string(rng()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path missing = dir / "missing.pddl";
  CHECK_THROWS_WITH(pddl::load_domain(missing), "cannot open PDDL file '" + missing.string() + "'");
  const std::filesystem::path bad = dir / "domain.pddl";
  {
    std::ofstream out(bad);
    out << "(define (domain x)\n  (:predicates (P))\n";
  }
  CHECK_THROWS_WITH(pddl::load_domain(bad), bad.string() + " [line 3, col 1] unexpected end of file: '(' opened at "
                                                           "line 1, col 1 is never closed");
  // find_domains lists only folders holding both files.
  std::filesystem::create_directories(dir / "half");
  std::ofstream(dir / "half" / "domain.pddl") << "(define (domain half))";
  std::filesystem::create_directories(dir / "full");
  std::ofstream(dir / "full" / "domain.pddl") << "(define (domain full))";
  std::ofstream(dir / "full" / "problem.pddl") << "(define (problem f) (:domain full) (:init))";
  CHECK(pddl::find_domains(dir) == std::vector<std::string>{"full"});
  CHECK(pddl::load_task(dir / "full").operators.empty());
  CHECK_THROWS_WITH(pddl::find_domains(missing), "domains directory '" + missing.string() +
                                                     "' does not exist or is not a directory");
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// The paper domains. The spec below is the reconstructed Table IV written independently of the
// PDDL files (see each domain's README for the fixes): every operator's positive and negative
// preconditions, adds and deletes.

namespace {

struct OperatorSpec {
  std::set<std::string> pre_pos, pre_neg, add, del;
};

const std::map<std::string, OperatorSpec> table_iv = {
    {"push_wall", {{"(OnTable o)"}, {"(AtEdge o)", "(AtWall o)", "(AfterFlip o)"}, {"(AtWall o)"}, {}}},
    {"pull_wall", {{"(OnTable o)"}, {"(AtEdge o)", "(AtWall o)", "(AfterFlip o)"}, {"(AtWall o)"}, {}}},
    {"pivot", {{"(AtWall o)", "(OnTable o)"}, {"(AfterFlip o)"}, {"(AfterFlip o)"}, {}}},
    {"pull_center", {{"(AtWall o)", "(AfterFlip o)", "(OnTable o)"}, {}, {}, {"(AtWall o)"}}},
    {"push_edge", {{"(OnTable o)"}, {"(AtEdge o)", "(AtWall o)", "(AfterFlip o)"}, {"(AtEdge o)"}, {}}},
    {"pull_edge", {{"(OnTable o)"}, {"(AtEdge o)", "(AtWall o)", "(AfterFlip o)"}, {"(AtEdge o)"}, {}}},
    {"pick_edge",
     {{"(AtEdge o)", "(PartGraspable o)", "(HandEmpty r)"}, {}, {"(InHand o)"}, {"(HandEmpty r)"}}},
    {"pick_center",
     {{"(AfterFlip o)", "(PartGraspable o)", "(HandEmpty r)"}, {"(AtWall o)"}, {"(InHand o)"}, {"(HandEmpty r)"}}},
    {"pick_tool",
     {{"(Graspable o)", "(Reachable t)", "(HandEmpty r)"}, {"(ReadyPull t o)"}, {"(InHand t)"}, {"(HandEmpty r)"}}},
    {"place_toolmove",
     {{"(InHand t)", "(OnTable o)"}, {"(HandEmpty r)", "(Reachable o)", "(ReadyPull t o)"}, {"(ReadyPull t o)"}, {}}},
    {"pull_tool",
     {{"(ReadyPull t o)", "(InHand t)", "(OnTable o)"}, {"(Reachable o)", "(HandEmpty r)"}, {"(Reachable o)"}, {}}},
    {"place_tool", {{"(InHand t)"}, {"(HandEmpty r)"}, {"(HandEmpty r)"}, {"(InHand t)"}}},
    {"pick_object",
     {{"(Reachable o)", "(Graspable o)", "(HandEmpty r)"}, {}, {"(InHand o)"}, {"(HandEmpty r)"}}},
};

pddl::Task paper_domain(const std::string& name) { return pddl::load_task(domains_dir / name); }

std::set<std::string> atom_names(const pddl::Task& t, const pddl::AtomSet& s) {
  const auto v = t.describe(s);
  return {v.begin(), v.end()};
}

// All 2^n states over the task's atoms (n <= 8 in the paper domains).
std::vector<pddl::SymbolicState> all_states(const pddl::Task& t) {
  REQUIRE(t.num_atoms() <= 16);
  std::vector<pddl::SymbolicState> out;
  for (std::size_t bits = 0; bits < (std::size_t{1} << t.num_atoms()); ++bits) {
    pddl::SymbolicState s = t.empty_state();
    for (std::size_t a = 0; a < t.num_atoms(); ++a)
      if ((bits >> a) & 1u) s.set(a);
    out.push_back(std::move(s));
  }
  return out;
}

bool subset(const std::set<std::string>& a, const std::set<std::string>& b) {
  return std::includes(b.begin(), b.end(), a.begin(), a.end());
}

// Every applicable operator sequence of length 1..max_len from init whose last state satisfies the
// goal (depth-first over all sequences: the domains are tiny, so this is exhaustive).
void goal_sequences(const pddl::Task& t, const pddl::SymbolicState& s, std::vector<std::string>& prefix,
                    std::size_t max_len, std::set<std::vector<std::string>>& out) {
  if (!prefix.empty() && pddl::satisfies(s, *t.goal)) out.insert(prefix);
  if (prefix.size() == max_len) return;
  for (int i : t.applicable_operators(s)) {
    const pddl::GroundOperator& op = t.operators[static_cast<std::size_t>(i)];
    prefix.push_back(op.name);
    goal_sequences(t, pddl::succ(s, op), prefix, max_len, out);
    prefix.pop_back();
  }
}

}  // namespace

TEST_CASE("the three paper domains parse, with the Table V initial states and goals", "[pddl][domains]") {
  const std::vector<std::string> listed = pddl::find_domains(domains_dir);
  for (const std::string name : {"npm", "ppm", "pm"})
    CHECK(std::find(listed.begin(), listed.end(), name) != listed.end());

  const pddl::Task npm = paper_domain("npm");
  CHECK(operator_names(npm) == std::set<std::string>{"push_wall", "pivot", "pull_wall", "pull_center"});
  CHECK(atom_names(npm, npm.init) == std::set<std::string>{"(OnTable o)"});
  REQUIRE(npm.goal);
  CHECK(atom_names(npm, npm.goal->positive) == std::set<std::string>{"(AfterFlip o)"});
  CHECK(atom_names(npm, npm.goal->negative) == std::set<std::string>{"(AtWall o)"});

  const pddl::Task ppm = paper_domain("ppm");
  CHECK(operator_names(ppm) == std::set<std::string>{"push_wall", "pivot", "pull_wall", "pull_center", "pull_edge",
                                                     "pick_edge", "pick_center", "push_edge"});
  CHECK(atom_names(ppm, ppm.init) == std::set<std::string>{"(HandEmpty r)", "(PartGraspable o)", "(OnTable o)"});
  REQUIRE(ppm.goal);
  CHECK(atom_names(ppm, ppm.goal->positive) == std::set<std::string>{"(InHand o)"});
  CHECK(ppm.goal->negative.empty());

  const pddl::Task pm = paper_domain("pm");
  CHECK(operator_names(pm) ==
        std::set<std::string>{"pick_tool", "pull_tool", "place_toolmove", "place_tool", "pick_object"});
  // block and tool inherit from item: Reachable and InHand range over both (2 + 2 atoms), ReadyPull
  // over tool x block (1), Graspable, OnTable, HandEmpty one each: 8 atoms.
  CHECK(pm.num_atoms() == 8);
  CHECK(atom_names(pm, pm.init) ==
        std::set<std::string>{"(Graspable o)", "(Reachable t)", "(HandEmpty r)", "(OnTable o)"});
  REQUIRE(pm.goal);
  CHECK(atom_names(pm, pm.goal->positive) == std::set<std::string>{"(InHand o)"});

  // Together: the 13 operators of Table IV, each mapping to its lifted action.
  std::set<std::string> all;
  for (const pddl::Task* t : {&npm, &ppm, &pm})
    for (const auto& op : t->operators) {
      CHECK(op.name == op.action_name);  // one instantiation each, so the paper's plain names
      all.insert(op.name);
    }
  CHECK(all.size() == 13);
  // The paper: the part of an operator's name before the underscore is its skill policy.
  std::set<std::string> skills;
  for (const std::string& name : all) skills.insert(pddl::skill_of(name));
  CHECK(skills == std::set<std::string>{"push", "pivot", "pull", "pick", "place"});
  std::set<std::string> spec;
  for (const auto& [name, s] : table_iv) spec.insert(name);
  CHECK(all == spec);
}

TEST_CASE("each Table IV operator: applicability and effects in every state", "[pddl][domains]") {
  for (const std::string domain : {"npm", "ppm", "pm"}) {
    const pddl::Task t = paper_domain(domain);
    const std::vector<pddl::SymbolicState> states = all_states(t);
    for (const pddl::GroundOperator& op : t.operators) {
      INFO(domain << ": " << op.name);
      const OperatorSpec& spec = table_iv.at(op.name);
      CHECK(atom_names(t, op.pre_positive) == spec.pre_pos);
      CHECK(atom_names(t, op.pre_negative) == spec.pre_neg);
      CHECK(atom_names(t, op.add) == spec.add);
      CHECK(atom_names(t, op.del) == spec.del);
      std::size_t applicable_count = 0;
      for (const pddl::SymbolicState& s : states) {
        const std::set<std::string> holds = atom_names(t, s);
        bool expect = subset(spec.pre_pos, holds);
        for (const std::string& a : spec.pre_neg) expect = expect && holds.count(a) == 0;
        REQUIRE(pddl::applicable(s, op) == expect);
        if (!expect) {
          // A search must never step through a failed precondition.
          REQUIRE_THROWS_WITH(pddl::succ(s, op), "succ: operator '" + op.name + "' is not applicable in this state");
          continue;
        }
        ++applicable_count;
        std::set<std::string> after;
        for (const std::string& a : holds)
          if (spec.del.count(a) == 0) after.insert(a);
        after.insert(spec.add.begin(), spec.add.end());
        REQUIRE(atom_names(t, pddl::succ(s, op)) == after);
      }
      // Each precondition literal halves the states: 2^(n - |pre|) states are applicable.
      CHECK(applicable_count == (std::size_t{1} << (t.num_atoms() - spec.pre_pos.size() - spec.pre_neg.size())));
    }
  }
}

TEST_CASE("bounded search from the Table V init finds exactly the paper's skeleton families", "[pddl][domains]") {
  using Seqs = std::set<std::vector<std::string>>;
  const std::map<std::string, Seqs> expected = {
      {"npm", {{"push_wall", "pivot", "pull_center"}, {"pull_wall", "pivot", "pull_center"}}},
      {"ppm",
       {{"push_edge", "pick_edge"},
        {"pull_edge", "pick_edge"},
        {"push_wall", "pivot", "pull_center", "pick_center"},
        {"pull_wall", "pivot", "pull_center", "pick_center"}}},
      {"pm", {{"pick_tool", "place_toolmove", "pull_tool", "place_tool", "pick_object"}}},
  };
  for (const auto& [domain, families] : expected) {
    INFO(domain);
    const pddl::Task t = paper_domain(domain);
    REQUIRE(t.goal);
    Seqs found;
    std::vector<std::string> prefix;
    goal_sequences(t, t.init, prefix, 5, found);
    CHECK(found == families);
  }
}

TEST_CASE("states hash and compare by their atoms", "[pddl]") {
  const pddl::Task t = paper_domain("pm");
  std::unordered_set<pddl::SymbolicState, pddl::AtomSetHash> seen;
  for (const pddl::SymbolicState& s : all_states(t)) seen.insert(s);
  CHECK(seen.size() == 256);
  // A state rebuilt from its atom names is the same key.
  const pddl::SymbolicState again = t.state_from_atoms(t.describe(t.init), "symbolic_init");
  CHECK(again == t.init);
  CHECK(again.hash() == t.init.hash());
  CHECK(seen.count(again) == 1);
}

TEST_CASE("symbolic states and goals from request text", "[pddl]") {
  const pddl::Task t = paper_domain("npm");
  const pddl::SymbolicState s = t.state_from_atoms({"(ontable O)", "(AtWall o)"}, "symbolic_init");
  CHECK(atom_names(t, s) == std::set<std::string>{"(OnTable o)", "(AtWall o)"});
  CHECK_THROWS_WITH(t.state_from_atoms({"(OnTable o)", "(AtWal o)"}, "symbolic_init"),
                    "symbolic_init[1] [line 1, col 2] unknown predicate 'AtWal'");
  CHECK_THROWS_WITH(t.state_from_atoms({"(OnTable b)"}, "symbolic_init"),
                    "symbolic_init[0] [line 1, col 10] undeclared object 'b'");
  const pddl::Goal g = t.goal_from_literals({"(AfterFlip o)", "(not (AtWall o))"}, "symbolic_goal");
  CHECK(atom_names(t, g.positive) == atom_names(t, t.goal->positive));
  CHECK(atom_names(t, g.negative) == atom_names(t, t.goal->negative));
  CHECK_FALSE(t.goal_from_literals({"(AtWall o)", "(not (AtWall o))"}, "symbolic_goal").satisfiable);
}

TEST_CASE("hostile input: deep nesting is refused, random edits never escape as anything but ParseError",
          "[pddl]") {
  // 256 lists may be open at once; the 257th '(' (column 257) is refused.
  CHECK_THROWS_WITH(pddl::parse_domain(std::string(1000, '('), "deep.pddl"),
                    "deep.pddl [line 1, col 257] lists nested deeper than 256");

  std::vector<std::string> sources = {join(test_domain)};
  for (const std::string domain : {"npm", "ppm", "pm"}) {
    std::ifstream in(domains_dir / domain / "domain.pddl");
    sources.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string alphabet = "()?-;:= \nabo";
  std::mt19937_64 rng(7);
  std::size_t parsed = 0, rejected = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string text = sources[static_cast<std::size_t>(trial) % sources.size()];
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t pos = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: text.erase(pos, 1); break;
        case 1: text.insert(pos, 1, c); break;
        default: text[pos] = c; break;
      }
    }
    try {
      const pddl::Domain d = pddl::parse_domain(text, "fuzz.pddl");
      ++parsed;
      pddl::Problem p;
      p.objects = d.constants;
      (void)pddl::ground(d, p);
    } catch (const pddl::ParseError& e) {
      ++rejected;
      CHECK(std::string(e.what()).rfind("fuzz.pddl [line ", 0) == 0);
    }
  }
  // Both outcomes occur (an edit inside a comment or a name keeps the text valid; a stray paren not).
  CHECK(parsed > 0);
  CHECK(rejected > 0);
}
