#include "planner/core/mcts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lsp::planner {

const std::vector<ConfigField<MctsConfig>>& mcts_fields() {
  using F = ConfigField<MctsConfig>;
  static const std::vector<F> f = {F::number("exploration", &MctsConfig::exploration, 0.0, std::numeric_limits<double>::infinity()),
                                   F::integer("max_length", &MctsConfig::max_length, 1, std::numeric_limits<int>::max())};
  return f;
}

Mcts::Mcts(const pddl::Task& task, pddl::SymbolicState init, SkeletonEvaluator evaluator, MctsConfig config, std::uint64_t seed)
    : task_(&task), evaluator_(std::move(evaluator)), config_(config), rng_(seed) {
  check_fields(mcts_fields(), config_, "mcts");
  if (init.num_atoms() != task.num_atoms()) throw std::invalid_argument("mcts: initial state has the wrong number of atoms");
  add_node(std::move(init), -1, -1);
}

int Mcts::add_node(pddl::SymbolicState s, int parent, int op) {
  Node n;
  n.state = std::move(s);
  n.parent = parent;
  n.op = op;
  n.depth = parent < 0 ? 0 : nodes_[parent].depth + 1;
  nodes_.push_back(std::move(n));
  const int id = static_cast<int>(nodes_.size()) - 1;
  if (parent >= 0) {
    nodes_[parent].children.push_back(id);
    nodes_[id].solved = evaluate(skeleton(id), nodes_[id].state);
  }
  Node& m = nodes_[id];
  if (!m.solved && m.depth < config_.max_length) {
    m.untried = task_->applicable_operators(m.state);
    std::shuffle(m.untried.begin(), m.untried.end(), rng_);
  }
  m.dead_end = !m.solved && m.untried.empty();
  m.exhausted = m.dead_end;
  return id;
}

std::vector<int> Mcts::skeleton(int n) const {
  std::vector<int> ops;
  for (; n > 0; n = nodes_[n].parent) ops.push_back(nodes_[n].op);
  std::reverse(ops.begin(), ops.end());
  return ops;
}

bool Mcts::evaluate(const std::vector<int>& ops, const pddl::SymbolicState& s) { return evaluator_(ops, s); }

double Mcts::ucb(int child, int parent) const {
  const Node& c = nodes_[child];
  if (c.visits == 0) return std::numeric_limits<double>::infinity();
  const double pv = std::max(1, nodes_[parent].visits);
  return c.reward / c.visits + config_.exploration * std::sqrt(2.0 * std::log(pv) / c.visits);
}

SearchStatus Mcts::step() {
  if (nodes_[0].exhausted) return SearchStatus::tree_exhausted;
  ++iterations_;
  std::vector<int> path{0};
  int n = 0;
  bool created = false;
  while (true) {
    Node& node = nodes_[n];
    if (node.solved || node.dead_end) break;
    if (!node.untried.empty()) {
      const int op = node.untried.back();
      node.untried.pop_back();
      // succ() throws if op is not applicable: the tree only holds applicable operators.
      pddl::SymbolicState next = pddl::succ(nodes_[n].state, task_->operators[op]);
      n = add_node(std::move(next), n, op);
      path.push_back(n);
      created = true;
      break;
    }
    int best = -1;
    double bu = -std::numeric_limits<double>::infinity();
    for (int c : node.children) {
      if (nodes_[c].exhausted) continue;
      const double u = ucb(c, n);
      if (u > bu) bu = u, best = c;
    }
    if (best < 0) break;
    n = best;
    path.push_back(n);
  }

  double reward = 0.0;
  std::vector<int> solution;
  if (nodes_[n].solved) {
    reward = 1.0;
    solution = skeleton(n);
  } else if (created && !nodes_[n].dead_end) {
    // Simulation: random applicable operators, each prefix evaluated, until reached / dead end / length.
    std::vector<int> ops = skeleton(n);
    pddl::SymbolicState s = nodes_[n].state;
    while (static_cast<int>(ops.size()) < config_.max_length) {
      const std::vector<int> app = task_->applicable_operators(s);
      if (app.empty()) break;
      const int op = app[std::uniform_int_distribution<std::size_t>(0, app.size() - 1)(rng_)];
      s = pddl::succ(s, task_->operators[op]);
      ops.push_back(op);
      if (evaluate(ops, s)) {
        reward = 1.0;
        solution = ops;
        break;
      }
    }
  }
  for (int id : path) {
    nodes_[id].visits += 1;
    nodes_[id].reward += reward;
  }
  // Exhaustion bottom-up along the path.
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    Node& node = nodes_[*it];
    if (node.solved || !node.untried.empty()) continue;
    bool all = true;
    for (int c : node.children) all = all && nodes_[c].exhausted;
    node.exhausted = node.dead_end || all;
  }
  if (reward > 0.0) {
    ++solved_iterations_;
    solutions_.push_back(std::move(solution));
    return SearchStatus::solved;
  }
  return nodes_[0].exhausted ? SearchStatus::tree_exhausted : SearchStatus::in_progress;
}

}  // namespace lsp::planner
