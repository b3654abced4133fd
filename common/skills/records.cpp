// The library's skill records: push, pivot, pull, pick, place. What each skill means to the trainer,
// the planner and verification is written here once (the MDPs are in their own files).

#include "common/skills/registry.hpp"

#include <cmath>

#include "common/skills/frames.hpp"
#include "common/skills/pivot.hpp"
#include "common/skills/push.hpp"
#include "common/skills/velocity_skill.hpp"

namespace lsp::skills {
namespace {

void se2_gamma(const double* start, const double* goal, double* out) {
  const Eigen::Vector3d r = se2_in_frame(Eigen::Vector3d(start[0], start[1], start[2]), Eigen::Vector3d(goal[0], goal[1], goal[2]));
  out[0] = r(0), out[1] = r(1), out[2] = r(2);
}
void se2_phi(const double* state, const double* goal, double* out) {
  const Eigen::Vector3d w = se2_from_frame(Eigen::Vector3d(state[0], state[1], state[2]), Eigen::Vector3d(goal[0], goal[1], goal[2]));
  out[0] = w(0), out[1] = w(1), out[2] = w(2);
}
void se3_gamma(const double* start, const double* goal, double* out) {
  const Pose6 r = pose_in_frame(Eigen::Map<const Pose6>(start), Eigen::Map<const Pose6>(goal));
  for (int i = 0; i < 6; ++i) out[i] = r(i);
}
void se3_phi(const double* state, const double* goal, double* out) {
  const Pose6 w = se3_from_frame(Eigen::Map<const Pose6>(state), Eigen::Map<const Pose6>(goal));
  for (int i = 0; i < 6; ++i) out[i] = w(i);
}

// Settings per profile {tiny, quick, paper}; the measurements behind them: docs/decisions/training-profiles.md.
std::map<std::string, TrainingEntry> profiles(const TrainingEntry& tiny, const TrainingEntry& quick, const TrainingEntry& paper) {
  return {{"tiny", tiny}, {"quick", quick}, {"paper", paper}};
}
TrainingEntry entry(int state_nodes, int action_nodes, int iterations, int backups, double eps_v, double eps_a, int rmax_v, int rmax_a,
                    int sweeps, int top_k, int horizon, int validation_starts, int eval_starts) {
  TrainingEntry e;
  e.state_nodes = state_nodes, e.action_nodes = action_nodes, e.iterations = iterations, e.backups = backups;
  e.eps_v = eps_v, e.eps_a = eps_a, e.rmax_v = rmax_v, e.rmax_a = rmax_a, e.sweeps = sweeps, e.top_k = top_k;
  e.horizon = horizon, e.validation_starts = validation_starts, e.eval_starts = eval_starts;
  return e;
}

// V^pi of every policy (docs/decisions/values.md): one-step backups until the bound on |V - V^pi| is
// 1 % of V's range, and the kept policy evaluated once more with 64-step backups.
TrainingEntry evaluated(TrainingEntry e) {
  e.backups = 1000, e.evaluation_tolerance = 1e-2, e.final_backups = 1000, e.final_steps = 64;
  return e;
}
// One backup per iteration (more diverged for push and pick), the kept policy evaluated at the end
// with 32-step backups (as accurate as 64 against Monte-Carlo returns, a third of the time).
TrainingEntry finally_evaluated(TrainingEntry e) {
  e.evaluation_tolerance = 1e-2, e.final_backups = 1000, e.final_steps = 32;
  return e;
}

SkillRecord push_record() {
  SkillRecord r;
  r.name = "push";
  r.make = [](const nlohmann::json& o) { return std::make_unique<PushSkill>(o); };
  r.state_dims = 6, r.world_dims = 3;
  r.position_columns = {0, 1}, r.angle_columns = {2}, r.observed_columns = {0, 1, 2};
  r.residual = [](const Eigen::RowVectorXd& s) { return regulated_residual(s, {0, 1, 2}, {2}); };
  r.gamma = [](const double* start, const double* goal, double* out) {
    se2_gamma(start, goal, out);
    out[3] = 0.0, out[4] = 0.0, out[5] = 0.0;  // default contact: flush on face 0, centred
  };
  r.phi = se2_phi;
  r.contact_columns = {3, 4, 5};
  r.execution = "pusher_face";
  // push (not tiny): V rounded to rank <= 20, patience 5, pose nodes graded towards the goal, value
  // iteration from the value of resting forever (V_k: "k steps, then rest", a lower bound, instead
  // of the k-step truncated return; the start's larger scale needs the finer rounding 2e-4). quick
  // has no final evaluation, whose backups through the all-action lookahead cost several times its
  // training; paper evaluates the kept policy with 32-step backups into V^pi (from the reference's
  // start of 0 that evaluation stalled far from it; docs/decisions/values.md).
  TrainingEntry quick = entry(21, 3, 22, 1, 1.5e-3, 1.5e-3, 100, 100, 4, 36, 800, 128, 1000);
  TrainingEntry paper = entry(21, 3, 30, 1, 1.5e-3, 1.5e-3, 100, 100, 5, 36, 800, 128, 1000);
  for (TrainingEntry* e : {&quick, &paper}) {
    e->rest_start = true;
    e->value_round = 2e-4;
    e->value_rank = 20;
    e->stop_patience = 5;
    for (const char* a : {"x", "y", "theta"}) e->skill_overrides["state_grid"][a]["grading"] = 2.0;
  }
  paper = finally_evaluated(paper);
  r.training = profiles(entry(21, 3, 9, 1, 3e-3, 3e-3, 20, 20, 3, 36, 600, 32, 64), quick, paper);
  return r;
}

SkillRecord pivot_record() {
  SkillRecord r;
  r.name = "pivot";
  r.make = [](const nlohmann::json& o) { return std::make_unique<PivotSkill>(o); };
  r.state_dims = 2, r.world_dims = 1;
  r.position_columns = {}, r.angle_columns = {0, 1}, r.observed_columns = {0}, r.goal_column = 1;
  r.residual = [](const Eigen::RowVectorXd& s) { return std::abs(s(0) - s(1)); };
  r.gamma = [](const double* start, const double* goal, double* out) { out[0] = start[0], out[1] = goal[0]; };
  r.phi = [](const double* state, const double*, double* out) { out[0] = state[0]; };
  r.execution = "wall_pivot";
  // 81 nodes per angle (quick: with the lookahead over all 11 actions). V is |beta - goal| across the
  // grid's diagonal; bilinear interpolation flattens it inside a cell, so the policy stops up to half
  // a cell short (51 nodes: 1.1 deg; docs/decisions/training-profiles.md).
  r.training = profiles(evaluated(entry(11, 5, 3, 1, 1e-2, 1e-2, 10, 10, 3, 4, 200, 32, 64)),
                        evaluated(entry(81, 11, 10, 1, 3e-4, 3e-4, 100, 100, 4, 11, 200, 64, 1000)),
                        evaluated(entry(81, 21, 20, 1, 1e-4, 1e-4, 100, 100, 5, 10, 200, 64, 1000)));
  return r;
}

SkillRecord pull_record() {
  SkillRecord r;
  r.name = "pull";
  r.make = [](const nlohmann::json& o) { return std::make_unique<VelocitySkill>("pull", VelocitySkill::Space::planar, o); };
  r.state_dims = 3, r.world_dims = 3;
  r.position_columns = {0, 1}, r.angle_columns = {2}, r.observed_columns = {0, 1, 2};
  r.residual = [](const Eigen::RowVectorXd& s) { return regulated_residual(s, {0, 1, 2}, {2}); };
  r.gamma = se2_gamma;
  r.phi = se2_phi;
  r.execution = "body_twist";
  r.training = profiles(evaluated(entry(21, 3, 3, 1, 1e-2, 1e-2, 10, 10, 3, 4, 300, 32, 64)),
                        evaluated(entry(21, 5, 10, 1, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 1000)),
                        evaluated(entry(31, 5, 20, 1, 1e-3, 1e-3, 60, 60, 5, 10, 300, 64, 1000)));
  return r;
}

// pick and place: the same 6-D pose regulation (end effector in the grasp or placement frame), two models;
// place is executed holding the object.
SkillRecord pose_record(const std::string& name, bool holds_object) {
  SkillRecord r;
  r.name = name;
  r.execution_holds_object = holds_object;
  r.make = [name](const nlohmann::json& o) { return std::make_unique<VelocitySkill>(name, VelocitySkill::Space::spatial, o); };
  r.state_dims = 6, r.world_dims = 6;
  r.position_columns = {0, 1, 2}, r.angle_columns = {3, 4, 5}, r.observed_columns = {0, 1, 2, 3, 4, 5};
  r.residual = [](const Eigen::RowVectorXd& s) { return regulated_residual(s, {0, 1, 2, 3, 4, 5}, {3, 4, 5}); };
  r.gamma = se3_gamma;
  r.phi = se3_phi;
  r.execution = "hand_pose";
  // tiny: no final evaluation (its 64-step backups would cost the tests minutes).
  r.training = profiles(entry(21, 3, 2, 1, 3e-3, 3e-3, 16, 16, 4, 4, 300, 32, 64),
                        finally_evaluated(entry(21, 3, 10, 1, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 1000)),
                        finally_evaluated(entry(21, 3, 12, 1, 3e-3, 3e-3, 30, 30, 4, 10, 300, 64, 1000)));
  return r;
}

}  // namespace

std::vector<SkillRecord> library_records() { return {push_record(), pivot_record(), pull_record(), pose_record("pick", false), pose_record("place", true)}; }

}  // namespace lsp::skills
