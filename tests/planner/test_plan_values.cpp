// The planner's value term (paper Eq. 8) is the discounted reward the plan's policies collect: with a
// trained tiny pull model, the objective's V at a step's skill state equals the return of rolling the
// stored policy out from there, within a tolerance derived from rollouts at the cell's grid nodes.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "common/policy/rollout.hpp"
#include "common/policy/skill_model.hpp"
#include "common/store/model_store.hpp"
#include "planner/core/objective.hpp"
#include "planner/core/planner.hpp"
#include "tests/temp_dir.hpp"
#include "trainer/ttpi/skill_store.hpp"

using namespace lsp;

TEST_CASE("the objective's value term of a plan is the discounted reward its policy collects", "[planner][slow]") {
  const test::TempDir dir("plan_values");
  trainer::TrainRequest req;
  req.profile = "tiny";
  REQUIRE(trainer::train_skills({"pull"}, dir.path(), req).front().saved);
  const planner::SkillLibrary lib = planner::load_skill_library(dir.path(), {"pull"});
  const policy::SkillModel pull = policy::load_skill_model(dir.path(), "pull");
  const planner::PlanningDomain d = planner::load_planning_domain(LSP_DOMAINS_DIR "/npm");

  planner::Target target;
  target.value = d.geometry.initial;
  target.scored = {0};
  const planner::SkeletonObjective obj(d.geometry, lib, {"pull_center"}, d.geometry.initial, target);
  const skills::Skill& skill = *pull.skill;
  const tt::Grid& g = skill.state_grid();
  policy::RolloutConfig rc;
  rc.steps = 1500;
  // Truncating the return at T steps drops at most gamma^T max|r| / (1 - gamma); max|r| over the box
  // is bounded by the reward at the corner of the state box with the largest action.
  const double r_max = 2.0 * std::sqrt(2.0) * 0.5 / 0.5 + 1.0 + 0.01 * 1.0;
  const double tail = std::pow(skill.gamma(), rc.steps) * r_max / (1.0 - skill.gamma());

  for (const double zx : {0.3, 0.5, 0.7}) {
    Eigen::VectorXd z(obj.num_variables());
    for (int j = 0; j < obj.num_variables(); ++j) z(j) = 0.5 * (obj.variables()[j].lo + obj.variables()[j].hi);
    z(0) = zx;
    const planner::Evaluation ev = obj.details(z);
    REQUIRE(ev.values.size() == 1);
    const Eigen::VectorXd s = ev.segment_states[0][0];
    tt::PointBatch x = s.transpose();
    // The cell's corner nodes: V interpolates them multilinearly, V(x) = sum_i w_i V(n_i), so
    // |V(x) - V^pi(x)| <= max_i |V(n_i) - V^pi(n_i)| + |sum_i w_i V^pi(n_i) - V^pi(x)|; the second term
    // is at most the spread of V^pi over the corners when V^pi is monotone across the cell.
    tt::PointBatch corners(1 << g.dims(), g.dims());
    for (int c = 0; c < corners.rows(); ++c)
      for (int k = 0; k < g.dims(); ++k) {
        const tt::Axis& a = g.axis(k);
        const int i = std::clamp(a.nearest(s(k)), 0, a.size() - 1);
        const int lo = a.node(i) <= s(k) ? std::min(i, a.size() - 2) : std::max(i - 1, 0);
        corners(c, k) = a.node(lo + ((c >> k) & 1));
      }
    const policy::RolloutResult at_x = policy::rollout(skill, pull.policy_function(), x, rc);
    const policy::RolloutResult at_corners = policy::rollout(skill, pull.policy_function(), corners, rc);
    const Eigen::VectorXd v_corners = pull.value_at(corners);
    const double node_error = (v_corners - at_corners.discounted_return).cwiseAbs().maxCoeff() + tail;
    const double spread = at_corners.discounted_return.maxCoeff() - at_corners.discounted_return.minCoeff();
    const double tol = node_error + spread + tail;
    INFO("x = " << zx << ": value term " << ev.values[0] << ", return " << at_x.discounted_return(0) << ", tolerance " << tol
                << " (nodes " << node_error << ", spread " << spread << ")");
    CHECK(ev.values[0] == Approx(pull.value_at(x)(0)).margin(1e-12));
    CHECK(std::abs(ev.values[0] - at_x.discounted_return(0)) <= tol);
  }
}
