#include "planner/execution/plan_execution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "common/base/text.hpp"
#include "common/sim/world.hpp"
#include "planner/execution/scene_from_geometry.hpp"

namespace lsp::planner {
namespace {

using sim::HandPose;
using skills::Pose6;

Pose6 object_of(const Eigen::VectorXd& x) { return x.segment<6>(kOx); }
Pose6 hand_of(const Eigen::VectorXd& x) { return x.segment<6>(kEx); }
Pose6 tool_of(const Eigen::VectorXd& x, double table_z) {
  Pose6 t;
  t << x(kTx), x(kTy), table_z, 0.0, 0.0, x(kTyaw);
  return t;
}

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

double final_error_of(const Eigen::VectorXd& x, const Target& t) {
  double e2 = 0.0;
  for (int c : t.scored) {
    const double d = is_angle(c) ? angle_diff(x(c), t.value(c)) : x(c) - t.value(c);
    e2 += d * d;
  }
  return std::sqrt(e2);
}

// How each operator kind (planner/core/operators/) is executed: the segments, their goals and the
// gripper. A kind the table does not list cannot be executed (an error naming it), never a default.
enum class ExecKind { planar, pivot, grasp_carry, tool_grasp, tool_place, tool_pull, tool_release };

ExecKind exec_kind(const OperatorSpec& op) {
  static const std::map<std::string, ExecKind> kinds = {
      {"planar", ExecKind::planar},         {"pivot", ExecKind::pivot},           {"grasp_carry", ExecKind::grasp_carry},
      {"tool_grasp", ExecKind::tool_grasp}, {"tool_place", ExecKind::tool_place}, {"tool_pull", ExecKind::tool_pull},
      {"tool_release", ExecKind::tool_release}};
  const auto it = kinds.find(op.kind);
  if (it == kinds.end()) throw std::invalid_argument("execute: operator '" + op.action + "' has kind '" + op.kind + "', which execution does not know");
  return it->second;
}

// One plan step in the simulator: the operator kind decides the segments, their goals and the gripper.
class StepRunner {
 public:
  StepRunner(sim::Executor& ex, const DomainGeometry& g, const std::map<std::string, policy::SkillModel>& models, double horizon)
      : ex_(ex), g_(g), models_(models), horizon_(horizon) {}

  ExecutedStep run(const OperatorSpec& op, const Eigen::VectorXd& planned_before, const Eigen::VectorXd& planned_after) {
    ExecutedStep st;
    st.action = op.action;
    st.skill = op.skill;
    st.success = true;
    const double t0 = ex_.world().time();
    const sim::Observation now = ex_.observe();
    sim::SegmentGoal goal;
    const double z0 = g_.scene.table_z;
    switch (exec_kind(op)) {
      case ExecKind::planar:
        goal.body = sim::SegmentGoal::Body::object;
        goal.planar << planned_after(kOx), planned_after(kOy), planned_after(kOyaw);
        segment(st, op.skill, goal, Contact::skill);
        break;
      case ExecKind::pivot:
        goal.beta_goal = sim::pivot_angle(object_of(planned_before), object_of(planned_after));
        goal.pivot_start = now.object;
        segment(st, op.skill, goal, Contact::skill);
        break;
      case ExecKind::grasp_carry: {
        // The grasp is fixed in the object's frame: where the plan holds the object at the end, applied
        // to where the object is now.
        const Pose6 offset = skills::se3_in_frame(hand_of(planned_after), object_of(planned_after));
        goal.body = sim::SegmentGoal::Body::hand;
        goal.hand = sim::nearest_equivalent_grasp(skills::se3_from_frame(offset, now.object), now.hand);
        segment(st, op.skill, goal, Contact::approach_open);
        if (!ex_.grip(0.0, 0.4)) return finish(st, t0);
        // Carry: the object, as it is really held, to where the plan has it.
        goal.held = sim::SegmentGoal::Body::object;
        goal.held_goal = object_of(planned_after);
        segment(st, op.skill, goal, Contact::none);
        break;
      }
      case ExecKind::tool_grasp: {
        const Pose6 offset = skills::se3_in_frame(hand_of(planned_after), tool_of(planned_after, z0));
        Pose6 tool_now;
        tool_now << now.tool(0), now.tool(1), z0, 0.0, 0.0, now.tool(2);
        goal.body = sim::SegmentGoal::Body::hand;
        goal.hand = sim::nearest_equivalent_grasp(skills::se3_from_frame(offset, tool_now), now.hand);
        segment(st, op.skill, goal, Contact::approach_open);
        if (!ex_.grip(0.0, 0.4)) return finish(st, t0);
        break;
      }
      case ExecKind::tool_place:
        goal.body = sim::SegmentGoal::Body::hand;
        goal.hand = hand_of(planned_after);
        goal.held = sim::SegmentGoal::Body::tool;
        goal.held_goal = tool_of(planned_after, z0);
        segment(st, op.skill, goal, Contact::approach_holding);
        break;
      case ExecKind::tool_pull:
        goal.body = sim::SegmentGoal::Body::tool;
        goal.planar << planned_after(kTx), planned_after(kTy), planned_after(kTyaw);
        segment(st, op.skill, goal, Contact::none);
        break;
      case ExecKind::tool_release:
        if (!ex_.grip(ex_.world().spec().physics.finger_open_m, 0.3)) return finish(st, t0);
        goal.body = sim::SegmentGoal::Body::hand;
        goal.hand = sim::nearest_equivalent_grasp(hand_of(planned_after), ex_.world().hand());
        segment(st, op.skill, goal, Contact::none);
        break;
    }
    return finish(st, t0);
  }

 private:
  enum class Contact { none, skill, approach_open, approach_holding };

  ExecutedStep& finish(ExecutedStep& st, double t0) {
    if (!ex_.failure().empty()) st.success = false;
    st.duration_s = ex_.world().time() - t0;
    return st;
  }

  void segment(ExecutedStep& st, const std::string& skill, const sim::SegmentGoal& goal, Contact contact) {
    if (!ex_.failure().empty()) {
      st.success = false;
      return;
    }
    const auto it = models_.find(skill);
    if (it == models_.end()) throw std::invalid_argument("execute: no trained policy loaded for skill '" + skill + "'");
    const policy::SkillModel& model = it->second;
    const sim::SkillExecution& mapping = sim::skill_execution(skill);
    const sim::PhysicsSpec& ph = ex_.world().spec().physics;
    bool ok = true;
    if (contact == Contact::skill && mapping.needs_contact()) {
      const sim::Observation o = ex_.observe();
      ok = ex_.transfer(mapping.contact(ex_.world(), o, goal), mapping.gripper_opening(ex_.world()), true);
    } else if (contact == Contact::approach_open || contact == Contact::approach_holding) {
      // Stand off along the approach axis (the hand's z, from the pads to the palm), then let the skill
      // make the final approach.
      Pose6 pre = sim::hand_goal(ex_.observe(), goal);
      const Eigen::Matrix3d R = skills::rotation_rpy(pre(3), pre(4), pre(5));
      pre.head<3>() += ph.approach_distance_m * R.col(2);
      ok = ex_.transfer(to_hand(pre, ex_.world().hand()), contact == Contact::approach_open ? ph.finger_open_m : -1.0, false);
    }
    if (!ok) {
      st.success = false;
      return;
    }
    const sim::SegmentResult r = ex_.run_segment(*model.skill, model.policy_function(), mapping, goal, horizon_);
    st.success = st.success && r.success;
    st.residual = std::max(st.residual, r.residual);
  }

  sim::Executor& ex_;
  const DomainGeometry& g_;
  const std::map<std::string, policy::SkillModel>& models_;
  double horizon_;
};

}  // namespace

Eigen::VectorXd observed_configuration(const DomainGeometry& g, const sim::SimWorld& w) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(g.dims());
  x.segment<6>(kOx) = w.object_pose();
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
    const Eigen::VectorXd seen = observed_configuration(g, world);
    st.off_plan = off_plan(g, seen, after);
    st.plan = plan_index;
    out.steps.push_back(st);
    if (!ex.failure().empty()) break;
    const bool last = k + 1 == current.actions.size();
    const bool off = last ? final_error_of(seen, query.target) >= g.success_error : st.off_plan > replan_error;
    if (!off || static_cast<int>(out.replans.size()) >= config.max_replans) continue;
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
  out.final_configuration = observed_configuration(g, world);
  out.final_error = final_error_of(out.final_configuration, query.target);
  out.failure = ex.failure();
  out.success = out.failure.empty() && out.final_error < g.success_error;
  out.sim_s = world.time();
  out.samples = ex.samples();
  out.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace lsp::planner
