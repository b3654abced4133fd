#include "trainer/ttpi/profiles.hpp"

#include <stdexcept>

#include "common/skills/skill.hpp"

namespace lsp::trainer {
namespace {

// Grid resolution and solver settings per (profile, skill). Node counts are odd so that 0 (the goal)
// is a node; action grids include 0 so the policy can stop. What the measurements behind them showed
// (lsp-train train/eval on the shared 2-core machine):
//  - State resolution bounds the success rate: between two nodes the interpolated A can prefer
//    "stop" (the goal node penalises motion), so without refinement pull stalled ~half a cell from the
//    goal (21 nodes: 0.78 success, 41: 1.0). The one-step lookahead refinement removes the stall
//    (pull, 21 nodes: 1.0 after one iteration), so 21 nodes suffice where ranks are the limit.
//  - Action resolution drives the rank of A. pick with 5 velocity nodes per axis: A cross error 0.1-0.3
//    at rank 30-60 and the iteration diverged; with 3 nodes: error 0.01-0.03, success 1.0. The
//    refinement chooses among the top-k candidates by lookahead, so a coarse action grid costs little.
//  - V horizon: one backup per iteration gives a V over `iterations` steps. pull and pivot need ~3 per
//    iteration for the value prediction on the whole domain (pull paper: 0.965 -> 0.993); pick and push
//    diverged with more than one (ranks saturate), so they keep one.
//  - push: the V cross must be tighter than the V rounding's noise floor. With eps 3e-3 (rounding
//    4e-4) the cross error fed back through the backups: V rank grew 5 -> 100 between iterations 8
//    and 20 and the cross error then exploded (0.005 -> 1.6), validation success peaking at 0.3-0.6
//    (eps 6e-3: faster growth; rmax 100: the same, later). With eps 1.5e-3 V stays at rank 7-8
//    (cross error 2e-4-4e-4) for 50 iterations and the success climbs to a plateau of 0.92-0.95.
//    The policy is the exact one-step lookahead over the whole push action grid (top_k = 36
//    = all actions): with the beam's top 10 by A, A's errors decided (validation 0.47 vs 0.78 at
//    iteration 16 with the same V). The remaining failures start within 0.2 m of the goal with more
//    than ~1.1 rad to turn and stop on the goal with 0.27-0.6 rad left: there, one push step moves the
//    slider 2.5 mm (cost equal to 0.031 rad of orientation under rho = 0.5) while turning it 0.009 rad,
//    and V prefers staying. 31 state nodes or 5 action nodes per axis reach the same plateau; more
//    iterations do not help (validation 0.945 at iteration 21, 0.80 at 37, V still rank 7), hence the
//    patience stop; 3 backups per iteration diverged (V rank 99 at iteration 4). What the near-goal
//    turn needed was resolution *where the goal is*, in the norm the cross and the rounding measure:
//    x, y, theta nodes graded towards 0 (sinh, g = 2; 21 nodes each) put a larger share of the grid,
//    hence of the Frobenius norm, near the goal. Measured (quick otherwise): validation 1.000 from
//    iteration 18, V rank 15-20; lsp-train eval 1000 starts over the whole box: success 0.997 (uniform
//    grid: 0.947). g = 3 concentrated too much: V rank 52 at iteration 11 and growing.
//  - Warm starts pay: the cross of each iteration continues from the previous pivots, so ranks keep
//    growing across iterations; cold crosses (initial rank 1, a few sweeps) stall at rank ~7 (quick
//    profile: pick 0.09 vs 1.0 validation success; pull A error 0.06-0.1 vs 5e-4; pivot 0.2 vs 0.015).
struct Setting {
  int state_nodes;        // every continuous state axis, unless the skill overrides below say otherwise
  int action_nodes;       // every continuous action axis
  int iterations;
  int backups;            // Bellman backups of V per iteration
  double eps_v, eps_a;    // cross eps of V and A
  int rmax_v, rmax_a;
  int sweeps;             // cross max_sweeps
  int top_k;
  int horizon;            // rollout steps (validation and evaluation)
  int validation_starts;
  int eval_starts;        // evaluation after training (stored metrics)
};

Setting setting(const std::string& profile, const std::string& skill) {
  // profile: tiny / quick / paper
  const int p = profile == "tiny" ? 0 : profile == "quick" ? 1 : 2;
  if (skill == "push") {
    const Setting s[3] = {{21, 3, 9, 1, 3e-3, 3e-3, 20, 20, 3, 36, 600, 32, 64},
                          {21, 3, 22, 1, 1.5e-3, 1.5e-3, 100, 100, 4, 36, 800, 128, 200},
                          {21, 3, 30, 1, 1.5e-3, 1.5e-3, 100, 100, 5, 36, 800, 128, 1000}};
    return s[p];
  }
  if (skill == "pivot") {
    const Setting s[3] = {{11, 5, 3, 1, 1e-2, 1e-2, 10, 10, 3, 4, 200, 32, 64},
                          {31, 11, 10, 3, 1e-3, 1e-3, 30, 30, 4, 10, 200, 64, 200},
                          {51, 21, 20, 3, 1e-4, 1e-4, 60, 60, 5, 10, 200, 64, 1000}};
    return s[p];
  }
  if (skill == "pull") {
    const Setting s[3] = {{21, 3, 3, 1, 1e-2, 1e-2, 10, 10, 3, 4, 300, 32, 64},
                          {21, 5, 10, 3, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 200},
                          {31, 5, 20, 3, 1e-3, 1e-3, 60, 60, 5, 10, 300, 64, 1000}};
    return s[p];
  }
  // pick, place: 6-D poses, 6-D velocities.
  const Setting s[3] = {{21, 3, 2, 1, 3e-3, 3e-3, 16, 16, 4, 4, 300, 32, 64},
                        {21, 3, 10, 1, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 200},
                        {21, 3, 12, 1, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 1000}};
  return s[p];
}

nlohmann::json nodes_overrides(const std::string& skill, int state_nodes, int action_nodes) {
  const auto probe = skills::make_skill(skill);
  nlohmann::json o = nlohmann::json::object();
  for (const auto& a : probe->state_grid().axes())
    if (!a.is_categorical()) o["state_grid"][a.name()] = {{"nodes", state_nodes}};
  for (const auto& a : probe->action_grid().axes())
    if (!a.is_categorical()) o["action_grid"][a.name()] = {{"nodes", action_nodes}};
  return o;
}

}  // namespace

std::vector<std::string> profile_names() { return {"quick", "paper", "tiny"}; }

TrainingProfile make_profile(const std::string& profile, const std::string& skill) {
  bool known = false;
  for (const auto& n : profile_names()) known = known || n == profile;
  if (!known) throw std::invalid_argument("unknown profile '" + profile + "'; allowed: quick, paper, tiny");
  bool skill_known = false;
  std::string allowed;
  for (const auto& n : skills::skill_names()) {
    skill_known = skill_known || n == skill;
    allowed += (allowed.empty() ? "" : ", ") + n;
  }
  if (!skill_known) throw std::invalid_argument("unknown skill '" + skill + "'; allowed: " + allowed);

  const Setting s = setting(profile, skill);
  TrainingProfile p;
  p.name = profile;
  p.skill = skill;
  p.skill_overrides = nodes_overrides(skill, s.state_nodes, s.action_nodes);
  TtpiConfig& t = p.ttpi;
  t.iterations = s.iterations;
  t.value_backups = s.backups;
  t.value_cross.eps = s.eps_v;
  t.value_cross.rmax = s.rmax_v;
  t.value_cross.max_sweeps = s.sweeps;
  t.advantage_cross.eps = s.eps_a;
  t.advantage_cross.rmax = s.rmax_a;
  t.advantage_cross.max_sweeps = s.sweeps;
  t.policy.top_k = s.top_k;
  // push: rounding V at 4e-4 removes the cross noise that otherwise feeds back through the Bellman
  // backups (see the push notes above; 1e-4: V rank 69 and diverging at iteration 8; 1.5e-3 over-smooths
  // V to rank 4 and the policy never succeeds). The validation success plateaus (0.92-0.95 from
  // iteration ~21), so training stops after 5 iterations without a new best.
  if (skill == "push" && profile != "tiny") {
    t.value_round = 4e-4;
    t.stop_patience = 5;
    // Pose nodes graded towards the goal (tt::Axis::graded, g = 2: spacing 2.8 cm / 0.17 rad at the
    // goal, 10 cm / 0.65 rad at the box edge, instead of 5 cm / 0.31 rad): see the push notes above.
    for (const char* a : {"x", "y", "theta"}) p.skill_overrides["state_grid"][a]["grading"] = 2.0;
  }
  t.validation_starts = s.validation_starts;
  t.validation_rollout.steps = s.horizon;
  p.eval.starts = s.eval_starts;
  p.eval.pairs = s.eval_starts;
  p.eval.rollout.steps = s.horizon;
  return p;
}

void set_state_nodes(TrainingProfile& p, int nodes) {
  if (nodes < 2 || nodes > 100000)
    throw std::invalid_argument("nodes = " + std::to_string(nodes) + " is out of range; allowed [2, 100000]");
  const auto probe = skills::make_skill(p.skill);
  for (const auto& a : probe->state_grid().axes())
    if (!a.is_categorical()) p.skill_overrides["state_grid"][a.name()] = {{"nodes", nodes}};
}

nlohmann::json to_json(const tt::CrossOptions& o) {
  return {{"rmax", o.rmax},           {"eps", o.eps},
          {"pivot_tol", o.pivot_tol}, {"max_sweeps", o.max_sweeps},
          {"converged_sweeps", o.converged_sweeps}, {"test_points", o.test_points},
          {"kick_rank", o.kick_rank}, {"initial_rank", o.initial_rank}};
}

nlohmann::json to_json(const TtpiConfig& c) {
  return {{"iterations", c.iterations},
          {"value_backups", c.value_backups},
          {"value_cross", to_json(c.value_cross)},
          {"advantage_cross", to_json(c.advantage_cross)},
          {"value_round", c.value_round},
          {"advantage_round", c.advantage_round},
          {"warm_start", c.warm_start},
          {"top_k", c.policy.top_k},
          {"refine", c.policy.refine},
          {"shift_margin", c.policy.shift_margin},
          {"validation_starts", c.validation_starts},
          {"validation_fraction", c.validation_fraction},
          {"validation_steps", c.validation_rollout.steps},
          {"keep_best", c.keep_best},
          {"stop_patience", c.stop_patience},
          {"seed", c.seed}};
}

nlohmann::json to_json(const EvalConfig& c) {
  return {{"starts", c.starts},
          {"pairs", c.pairs},
          {"start_fraction", c.start_fraction},
          {"pair_fraction", c.pair_fraction},
          {"horizon_steps", c.rollout.steps},
          {"seed", c.seed}};
}

EvalConfig eval_config_from_json(const nlohmann::json& j, EvalConfig d) {
  if (!j.is_object()) return d;
  d.starts = j.value("starts", d.starts);
  d.pairs = j.value("pairs", d.pairs);
  d.start_fraction = j.value("start_fraction", d.start_fraction);
  d.pair_fraction = j.value("pair_fraction", d.pair_fraction);
  d.rollout.steps = j.value("horizon_steps", d.rollout.steps);
  d.seed = j.value("seed", d.seed);
  return d;
}

}  // namespace lsp::trainer
