// MCTS over the paper domains' symbolic tasks: only applicable operators, the expected families found,
// determinism, termination.

#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "planner/core/mcts.hpp"
#include "planner_fixtures.hpp"
#include "planner/pddl/task.hpp"

using namespace lsp::planner;

namespace {

std::string lifted(const pddl::Task& t, const std::vector<int>& ops) {
  std::string s;
  for (int op : ops) s += (s.empty() ? "" : "-") + t.operators[op].action_name;
  return s;
}

// An evaluator that replays the skeleton from init, failing the test if any operator is not
// applicable, and accepts exactly the skeletons in `accept`.
SkeletonEvaluator replaying(const pddl::Task& t, const std::set<std::string>& accept, int* calls) {
  return [&t, accept, calls](const std::vector<int>& ops, const pddl::SymbolicState& final) {
    ++*calls;
    pddl::SymbolicState s = t.init;
    for (int op : ops) {
      REQUIRE(pddl::applicable(s, t.operators[op]));
      s = pddl::succ(s, t.operators[op]);
    }
    REQUIRE(s == final);
    return accept.count(lifted(t, ops)) > 0;
  };
}

}  // namespace

TEST_CASE("MCTS finds the accepted skeletons and never steps through a failed precondition", "[mcts]") {
  const std::vector<std::pair<std::string, std::set<std::string>>> cases{
      {"npm", {"push_wall-pivot-pull_center", "pull_wall-pivot-pull_center"}},
      {"ppm", {"push_edge-pick_edge", "pull_wall-pivot-pull_center-pick_center"}},
      {"pm", {"pick_tool-place_toolmove-pull_tool-place_tool-pick_object"}}};
  for (const auto& [name, accept] : cases) {
    const pddl::Task task = pddl::load_task(test::domains_dir() + "/" + name);
    int calls = 0;
    Mcts mcts(task, task.init, replaying(task, accept, &calls), MctsConfig{}, 3);
    Termination t;
    t.max_iterations = 200;
    t.solutions = 20;
    mcts.run(t);
    std::set<std::string> found;
    for (const auto& s : mcts.solutions()) found.insert(lifted(task, s));
    INFO(name << ": " << mcts.iterations() << " iterations, " << calls << " evaluations");
    CHECK(found == accept);
    // Tree invariant: every node's operator was applicable in its parent's state.
    for (std::size_t n = 1; n < mcts.nodes().size(); ++n) {
      const auto& node = mcts.nodes()[n];
      CHECK(pddl::applicable(mcts.nodes()[node.parent].state, task.operators[node.op]));
      CHECK(node.depth <= MctsConfig{}.max_length);
    }
  }
}

TEST_CASE("MCTS is deterministic for a seed and honours its termination", "[mcts]") {
  const pddl::Task task = pddl::load_task(test::domains_dir() + "/ppm");
  const std::set<std::string> accept{"push_edge-pick_edge", "pull_edge-pick_edge"};
  auto run = [&](std::uint64_t seed, int solutions) {
    int calls = 0;
    Mcts m(task, task.init, replaying(task, accept, &calls), MctsConfig{}, seed);
    Termination t;
    t.solutions = solutions;
    const SearchStatus st = m.run(t);
    return std::make_pair(st, m.solutions());
  };
  const auto a = run(9, 5), b = run(9, 5);
  CHECK(a.second == b.second);
  CHECK(a.first == SearchStatus::solved);
  CHECK(a.second.size() == 5);

  int calls = 0;
  Mcts never(task, task.init, replaying(task, {}, &calls), MctsConfig{}, 1);
  Termination t;
  t.max_iterations = 1000000;
  // Nothing is ever accepted: the search explores the whole bounded tree and says so.
  CHECK(never.run(t) == SearchStatus::tree_exhausted);
  CHECK(never.solutions().empty());

  Mcts budget(task, task.init, replaying(task, {}, &calls), MctsConfig{}, 1);
  Termination t2;
  t2.max_iterations = 3;
  CHECK(budget.run(t2) == SearchStatus::iterations_exhausted);
  CHECK(budget.iterations() == 3);

  Mcts late(task, task.init, replaying(task, accept, &calls), MctsConfig{}, 1);
  Termination t3;
  t3.deadline = Clock::now() - std::chrono::milliseconds(1);
  CHECK(late.run(t3) == SearchStatus::timeout);
  CHECK(late.iterations() == 0);
}

TEST_CASE("MCTS rejects bad configuration", "[mcts]") {
  const pddl::Task task = pddl::load_task(test::domains_dir() + "/npm");
  int calls = 0;
  MctsConfig c;
  c.max_length = 0;
  REQUIRE_THROWS_WITH(Mcts(task, task.init, replaying(task, {}, &calls), c, 0), Catch::Contains("mcts.max_length"));
  c = MctsConfig{};
  c.exploration = -1;
  REQUIRE_THROWS_WITH(Mcts(task, task.init, replaying(task, {}, &calls), c, 0), Catch::Contains("mcts.exploration"));
}
