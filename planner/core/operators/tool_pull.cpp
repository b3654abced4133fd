// tool_pull: pull the held hook, and the block in front of it, along the hook's direction by
// `distance` (towards the robot).

#include <cmath>

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class ToolPull final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 3; }
  bool needs_tool() const override { return true; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double* z, double* x, const SegmentRows& out,
             double* violation) const override {
    double viol = 0.0;
    const double dist = st.var(0, z, 0.0);
    const double ux = std::cos(x[kTyaw]), uy = std::sin(x[kTyaw]);
    const Eigen::Vector3d start(x[kTx], x[kTy], x[kTyaw]);
    const Eigen::Vector3d goal(x[kTx] + dist * ux, x[kTy] + dist * uy, x[kTyaw]);
    st.skill->gamma(start.data(), goal.data(), out.at(st.segments[0]));
    x[kTx] = goal(0), x[kTy] = goal(1);
    x[kOx] += dist * ux, x[kOy] += dist * uy;
    x[kEx] += dist * ux, x[kEy] += dist * uy;
    if (st.has(kOnTable)) viol += table_violation(sc, x[kOx], x[kOy]);
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene&, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::tool;
    goal.planar << after(kTx), after(kTy), after(kTyaw);
    robot.segment(goal, Approach::none);
  }

 private:
  std::string kind_ = "tool_pull";
  std::vector<std::string> vars_ = {"distance"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_tool_pull_model() { return std::make_unique<ToolPull>(); }

}  // namespace lsp::planner
