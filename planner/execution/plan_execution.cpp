#include "planner/execution/plan_execution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "common/base/text.hpp"
#include "common/sim/support_guard.hpp"
#include "common/sim/world.hpp"
#include "planner/execution/scene_from_geometry.hpp"

namespace lsp::planner {
namespace {

using sim::HandPose;
using skills::Pose6;

Pose6 object_of(const Eigen::VectorXd& x) { return x.segment<6>(kOx); }
Pose6 hand_of(const Eigen::VectorXd& x) { return x.segment<6>(kEx); }
HandPose to_hand(const Pose6& p, const HandPose& near) {
  return sim::hand_pose_from(p.head<3>(), skills::rotation_rpy(p(3), p(4), p(5)), near);
}

// Rotation angle between two poses' orientations, rad.
double rotation_between(const Pose6& a, const Pose6& b) {
  const Eigen::Matrix3d R = skills::rotation_rpy(a(3), a(4), a(5)).transpose() * skills::rotation_rpy(b(3), b(4), b(5));
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

double off_plan(const DomainGeometry& g, const Eigen::VectorXd& obs, const Eigen::VectorXd& plan) {
  double d2 = (obs.segment<3>(kOx) - plan.segment<3>(kOx)).squaredNorm();
  const double a = rotation_between(object_of(obs), object_of(plan));
  d2 += a * a;
  if (g.has_tool) {
    d2 += std::pow(obs(kTx) - plan(kTx), 2) + std::pow(obs(kTy) - plan(kTy), 2) + std::pow(angle_diff(obs(kTyaw), plan(kTyaw)), 2);
  }
  return std::sqrt(d2);
}

// The final error over the target's scored coordinates. When the object's whole orientation is scored
// it counts as the rotation angle between the observed and the target orientation (tilt included):
// roll-pitch-yaw differences are no distance near a side face, where one turn about the vertical
// shows as any split between roll and yaw. `x` is written on the target's face (observed_configuration).
double final_error_of(const Eigen::VectorXd& x, const Target& t) {
  const auto scored = [&](int c) { return std::find(t.scored.begin(), t.scored.end(), c) != t.scored.end(); };
  const bool whole = scored(kOroll) && scored(kOpitch) && scored(kOyaw);
  double e2 = whole ? std::pow(rotation_between(object_of(x), object_of(t.value)), 2) : 0.0;
  for (int c : t.scored) {
    if (whole && c >= kOroll && c <= kOyaw) continue;
    const double d = is_angle(c) ? angle_diff(x(c), t.value(c)) : x(c) - t.value(c);
    e2 += d * d;
  }
  return std::sqrt(e2);
}

// One plan step on the simulated robot: the step's operator model decides the segments, their goals
// and the gripper (OperatorModel::execute); each segment runs the step's skill policy closed-loop.
class StepRunner final : public StepRobot {
 public:
  StepRunner(sim::Executor& ex, const DomainGeometry& g, const std::map<std::string, policy::SkillModel>& models, double horizon)
      : ex_(ex), g_(g), models_(models), horizon_(horizon) {}

  ExecutedStep run(const OperatorSpec& op, const Eigen::VectorXd& planned_before, const Eigen::VectorXd& planned_after) {
    ExecutedStep st;
    st.action = op.action;
    st.skill = op.skill;
    st.success = true;
    step_ = &st;
    const double t0 = ex_.world().time();
    start_ = ex_.observe();
    op.model->execute(*this, g_.scene, planned_before, planned_after);
    if (!ex_.failure().empty()) st.success = false;
    st.duration_s = ex_.world().time() - t0;
    step_ = nullptr;
    return st;
  }

  const Pose6& object_at_start() const override { return start_.object; }
  const Eigen::Vector3d& tool_at_start() const override { return start_.tool; }
  Pose6 reachable_grasp(const Pose6& grasp) const override { return sim::nearest_equivalent_grasp(grasp, ex_.world().hand()); }
  bool grip(bool open, double seconds) override { return ex_.grip(open ? ex_.world().spec().physics.finger_open_m : 0.0, seconds); }

  void segment(const skills::SegmentGoal& goal, Approach approach) override {
    ExecutedStep& st = *step_;
    if (!ex_.failure().empty()) {
      st.success = false;
      return;
    }
    const auto it = models_.find(st.skill);
    if (it == models_.end()) throw std::invalid_argument("execute: no trained policy loaded for skill '" + st.skill + "'");
    const policy::SkillModel& model = it->second;
    const sim::SkillExecution& mapping = sim::skill_execution(st.skill);
    const sim::PhysicsSpec& ph = ex_.world().spec().physics;
    bool ok = true;
    if (approach == Approach::skill_contact && mapping.needs_contact()) {
      const sim::Observation o = ex_.observe();
      ok = ex_.transfer(mapping.contact(ex_.world(), o, goal), mapping.gripper_opening(ex_.world()), true);
    } else if (approach == Approach::open_hand || approach == Approach::holding) {
      // Stand off along the approach axis (the hand's z, from the pads to the palm), then let the skill
      // make the final approach.
      const auto stand_off = [&] {
        Pose6 pre = sim::hand_goal(ex_.observe(), goal);
        const Eigen::Matrix3d R = skills::rotation_rpy(pre(3), pre(4), pre(5));
        pre.head<3>() += ph.approach_distance_m * R.col(2);
        return to_hand(pre, ex_.world().hand());
      };
      // Holding, the stand-off is taken again above it: what the hand carries may have drooped in the
      // pads since it was lifted (the hook held near its handle's end), and lowered as it hangs it
      // would meet what it is placed next to.
      ok = approach == Approach::open_hand ? ex_.transfer(stand_off(), ph.finger_open_m, false)
                                           : ex_.transfer(stand_off(), -1.0, false, stand_off);
    }
    if (!ok) {
      st.success = false;
      return;
    }
    const sim::SegmentResult r =
        ex_.run_segment(*model.skill, model.policy_function(sim::support_guard(ex_.world(), mapping, goal)), mapping, goal, horizon_);
    st.success = st.success && r.success;
    st.residual = std::max(st.residual, r.residual);
  }

 private:
  sim::Executor& ex_;
  const DomainGeometry& g_;
  const std::map<std::string, policy::SkillModel>& models_;
  double horizon_;
  ExecutedStep* step_ = nullptr;
  sim::Observation start_;
};

}  // namespace

Eigen::VectorXd observed_configuration(const DomainGeometry& g, const sim::SimWorld& w, const Eigen::VectorXd* reference, double tilt) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(g.dims());
  x.segment<6>(kOx) = w.object_pose();
  if (reference) {
    const Pose6 o = object_of(x), ref = object_of(*reference);
    Pose6 rest = o;
    rest.tail<3>() << ref(3), ref(4), skills::heading_on_rest(o, ref(3), ref(4));
    if (rotation_between(o, rest) <= tilt) x.segment<6>(kOx) = rest;
  }
  const HandPose h = w.hand();
  x.segment<3>(kEx) = h.position;
  x.segment<3>(kEroll) = skills::rpy_of(skills::rotation_rpy(0.0, h.pitch, h.yaw));
  if (g.has_tool) x.segment<3>(kTx) = w.tool_pose();
  return x;
}

ExecutionResult execute_plan(const PlanningDomain& domain, const SkillLibrary& library,
                             const std::map<std::string, policy::SkillModel>& models, const PlanQuery& query, const Solution& solution,
                             const ExecuteConfig& config) {
  const auto wall0 = std::chrono::steady_clock::now();
  const DomainGeometry& g = domain.geometry;
  if (config.max_replans < 0 || config.max_replans > 20)
    throw std::invalid_argument(outside_message("replan", config.max_replans, 0, 20));
  if (!(config.horizon_s > 0 && config.horizon_s <= 600))
    throw std::invalid_argument(outside_message("horizon_s", config.horizon_s, 0, 600, true));
  config.perturbation.validate();
  for (const auto& s : solution.evaluation.skills)
    if (!models.count(s)) throw std::invalid_argument("execute: no trained policy loaded for skill '" + s + "'");

  sim::SimWorld world(scene_spec(g));
  world.set_object_pose(object_of(query.initial));
  if (g.has_tool) world.set_tool_pose(query.initial.segment<3>(kTx));
  world.set_hand(to_hand(hand_of(query.initial), HandPose{}), 0.0);
  sim::Executor ex(world, config.perturbation);
  ex.set_stop(config.stop);
  ex.grip(0.0, 0.2);  // settle on the table

  ExecutionResult out;
  Solution current = solution;
  Eigen::VectorXd plan_start = query.initial;
  pddl::SymbolicState symbolic = query.symbolic_init;
  const double replan_error = world.spec().physics.replan_error;
  StepRunner runner(ex, g, models, config.horizon_s);
  int plan_index = 0;
  for (std::size_t k = 0; k < current.actions.size(); ++k) {
    const Eigen::VectorXd& before = k == 0 ? plan_start : current.evaluation.subgoals[k - 1];
    const Eigen::VectorXd& after = current.evaluation.subgoals[k];
    ex.set_label(static_cast<int>(out.steps.size()), current.evaluation.skills[k]);
    ExecutedStep st = runner.run(g.op(current.actions[k]), before, after);
    const int op = domain.task.find_operator(current.skeleton[k]);
    if (op >= 0 && pddl::applicable(symbolic, domain.task.operators[op])) symbolic = pddl::succ(symbolic, domain.task.operators[op]);
    const Eigen::VectorXd seen = observed_configuration(g, world, &after, replan_error);
    // What the step's effects say, corrected by what the poses show (start.json's atoms: a block
    // pushed out of reach is no longer Reachable, whatever the plan expected).
    if (!domain.start.empty()) symbolic = apply_start_facts(domain.start, derive_start_facts(domain.start, g, seen), symbolic);
    st.off_plan = off_plan(g, seen, after);
    st.plan = plan_index;
    out.steps.push_back(st);
    if (!ex.failure().empty()) break;
    const bool last = k + 1 == current.actions.size();
    const bool off = last ? final_error_of(seen, query.target) >= g.success_error : st.off_plan > replan_error;
    if (!off || plan_index >= config.max_replans) continue;
    ReplanRecord rr;
    rr.after_step = static_cast<int>(out.steps.size());
    rr.off_plan = st.off_plan;
    PlanQuery q = query;
    q.initial = seen;
    q.symbolic_init = symbolic;
    q.solutions = 1;
    q.deadline_ms.reset();
    PlannerConfig pc = config.planner;
    if (config.stop) pc.stop = config.stop;
    // A new plan must reach the target as closely as a first plan pauses at (first_solution_error),
    // not merely within the domain's success_error: executing it adds the skills' own final error.
    if (pc.error_threshold <= 0 && pc.first_solution_error > 0) pc.error_threshold = std::min(pc.first_solution_error, g.success_error);
    const PlanResult pr = plan(domain, library, q, pc);
    if (!pr.solutions.empty()) {
      current = pr.solutions.front();
      plan_start = seen;
      rr.actions = current.actions;
      ++plan_index;
      k = static_cast<std::size_t>(-1);  // the loop's ++ starts the new plan at step 0
    }
    out.replans.push_back(std::move(rr));
  }
  out.final_configuration = observed_configuration(g, world, &query.target.value, replan_error);
  out.final_error = final_error_of(out.final_configuration, query.target);
  out.failure = ex.failure();
  out.success = out.failure.empty() && out.final_error < g.success_error;
  out.sim_s = world.time();
  out.samples = ex.samples();
  out.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace lsp::planner
