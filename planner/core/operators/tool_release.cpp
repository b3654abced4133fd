// tool_release: put the hook down where it is and lift the gripper by the scene's release_lift.

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class ToolRelease final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 6; }
  bool needs_tool() const override { return true; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double*, double* x, const SegmentRows& out,
             double*) const override {
    const skills::Pose6 ee = pose6(x + kEx);
    skills::Pose6 ET = ee;
    ET(2) += sc.release_lift;
    st.skill->gamma(ee.data(), ET.data(), out.at(st.segments[0]));
    set_pose(x + kEx, ET);
  }

  void execute(StepRobot& robot, const Scene&, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    if (!robot.grip(true, 0.3)) return;
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::hand;
    goal.hand = robot.reachable_grasp(pose6(after.data() + kEx));
    robot.segment(goal, Approach::none);
  }

 private:
  std::string kind_ = "tool_release";
  std::vector<std::string> vars_ = {};
};

}  // namespace

std::unique_ptr<OperatorModel> make_tool_release_model() { return std::make_unique<ToolRelease>(); }

}  // namespace lsp::planner
