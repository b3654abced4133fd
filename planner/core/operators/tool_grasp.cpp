// tool_grasp: pick the hook lying on the table at a distance s along its handle.

#include <cmath>

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class ToolGrasp final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 6; }
  bool needs_tool() const override { return true; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double* z, double* x, const SegmentRows& out,
             double* violation) const override {
    double viol = 0.0;
    const double sgrip = st.var(0, z, 0.5 * sc.hook_handle);
    skills::Pose6 G;
    G << x[kTx] + sgrip * std::cos(x[kTyaw]), x[kTy] + sgrip * std::sin(x[kTyaw]), sc.table_z + sc.hook_height, 0.0, 0.0, x[kTyaw];
    if (st.has(kReach)) viol += reach_violation(sc, G(0), G(1));
    const skills::Pose6 ee = pose6(x + kEx);
    st.skill->gamma(ee.data(), G.data(), out.at(st.segments[0]));
    set_pose(x + kEx, G);
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene& sc, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    const skills::Pose6 offset = skills::se3_in_frame(pose6(after.data() + kEx), tool_pose6(after.data(), sc.table_z));
    const Eigen::Vector3d& t = robot.tool_at_start();
    skills::Pose6 tool_now;
    tool_now << t(0), t(1), sc.table_z, 0.0, 0.0, t(2);
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::hand;
    goal.hand = robot.reachable_grasp(skills::se3_from_frame(offset, tool_now));
    robot.segment(goal, Approach::open_hand);
    robot.grip(false, 0.4);
  }

 private:
  std::string kind_ = "tool_grasp";
  std::vector<std::string> vars_ = {"s"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_tool_grasp_model() { return std::make_unique<ToolGrasp>(); }

}  // namespace lsp::planner
