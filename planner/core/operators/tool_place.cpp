// tool_place: place the held hook behind the block, its pulling direction at `angle` to the radial
// direction from the block to the robot base; the block sits in the inner corner of the L.

#include <cmath>

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class ToolPlace final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 6; }
  bool needs_tool() const override { return true; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double* z, double* x, const SegmentRows& out,
             double* violation) const override {
    double viol = 0.0;
    // The grasp offset along the handle is rigid while the hook is held: recover it.
    const double sgrip = (x[kEx] - x[kTx]) * std::cos(x[kTyaw]) + (x[kEy] - x[kTy]) * std::sin(x[kTyaw]);
    const double phi = st.var(0, z, 0.0);
    const double radial = std::atan2(sc.base_y - x[kOy], sc.base_x - x[kOx]);
    const double tyaw = skills::wrap_angle(radial + phi);
    const double ux = std::cos(tyaw), uy = std::sin(tyaw);
    const Eigen::Vector3d ext = half_extents(sc.object_size, x[kOroll], x[kOpitch], x[kOyaw]);
    // The handle runs from the bar's corner towards the robot (tool +x = pulling direction); the
    // block sits in the inner corner of the L, against the bar: tool-frame (d, bar / 2).
    const double d = std::abs(ux) * ext(0) + std::abs(uy) * ext(1) + 0.5 * sc.hook_thickness;
    const double bx = d, by = 0.5 * sc.hook_bar;
    const double tx = x[kOx] - (ux * bx - uy * by), ty = x[kOy] - (uy * bx + ux * by);
    skills::Pose6 ET;
    ET << tx + sgrip * ux, ty + sgrip * uy, sc.table_z + sc.hook_height, 0.0, 0.0, tyaw;
    if (st.has(kReach)) viol += reach_violation(sc, ET(0), ET(1));
    if (st.has(kToolOnTable)) viol += table_violation(sc, tx, ty);
    const skills::Pose6 ee = pose6(x + kEx);
    st.skill->gamma(ee.data(), ET.data(), out.at(st.segments[0]));
    x[kTx] = tx, x[kTy] = ty, x[kTyaw] = tyaw;
    set_pose(x + kEx, ET);
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene& sc, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::hand;
    goal.hand = pose6(after.data() + kEx);
    goal.held = skills::SegmentGoal::Body::tool;
    goal.held_goal = tool_pose6(after.data(), sc.table_z);
    robot.segment(goal, Approach::holding);
  }

 private:
  std::string kind_ = "tool_place";
  std::vector<std::string> vars_ = {"angle"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_tool_place_model() { return std::make_unique<ToolPlace>(); }

}  // namespace lsp::planner
