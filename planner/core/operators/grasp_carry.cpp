// grasp_carry: approach a grasp of the object (from the top, or from the side with the gripper
// horizontal) and carry it rigidly to the subgoal (x, y, z, yaw): two segments of the same skill.

#include <cmath>

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class GraspCarry final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int segments() const override { return 2; }
  int skill_world_dims() const override { return 6; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double* z, double* x, const SegmentRows& out,
             double* violation) const override {
    double viol = 0.0;
    const Eigen::Vector3d ext = half_extents(sc.object_size, x[kOroll], x[kOpitch], x[kOyaw]);
    if (st.has(kOverhang)) viol += hinge(sc.edge_x + sc.min_overhang - (x[kOx] + ext(0)));
    if (st.has(kReach)) viol += reach_violation(sc, x[kOx], x[kOy]);
    skills::Pose6 G;
    if (st.side_grasp) {
      G << x[kOx] + ext(0), x[kOy], x[kOz], 0.0, sc.side_pitch, 0.0;
    } else {
      G << x[kOx], x[kOy], x[kOz] + ext(2), 0.0, 0.0, x[kOyaw];
    }
    const skills::Pose6 ee0 = pose6(x + kEx);
    // Carry: the grasp moves rigidly with the object, which translates and turns about the vertical.
    const double gx = st.var(0, z, x[kOx]), gy = st.var(1, z, x[kOy]), gz = st.var(2, z, x[kOz]);
    const double yaw = skills::wrap_angle(st.var(3, z, x[kOyaw]));
    const double dyaw = skills::wrap_angle(yaw - x[kOyaw]);
    const double c = std::cos(dyaw), s = std::sin(dyaw);
    const double ox = G(0) - x[kOx], oy = G(1) - x[kOy], oz = G(2) - x[kOz];
    skills::Pose6 GT;
    GT << gx + c * ox - s * oy, gy + s * ox + c * oy, gz + oz, G(3), G(4), skills::wrap_angle(G(5) + dyaw);
    if (st.has(kReach)) viol += reach_violation(sc, GT(0), GT(1));
    st.skill->gamma(ee0.data(), G.data(), out.at(st.segments[0]));  // approach
    st.skill->gamma(G.data(), GT.data(), out.at(st.segments[1]));   // carry
    x[kOx] = gx, x[kOy] = gy, x[kOz] = gz, x[kOyaw] = yaw;
    set_pose(x + kEx, GT);
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene&, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    // The grasp is fixed in the object's frame: where the plan holds the object at the end, applied
    // to where the object is now.
    const skills::Pose6 object = pose6(after.data() + kOx);
    const skills::Pose6 offset = skills::se3_in_frame(pose6(after.data() + kEx), object);
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::hand;
    goal.hand = robot.reachable_grasp(skills::se3_from_frame(offset, robot.object_at_start()));
    robot.segment(goal, Approach::open_hand);
    if (!robot.grip(false, 0.4)) return;
    // Carry: the object, as it is really held, to where the plan has it.
    goal.held = skills::SegmentGoal::Body::object;
    goal.held_goal = object;
    robot.segment(goal, Approach::none);
  }

 private:
  std::string kind_ = "grasp_carry";
  std::vector<std::string> vars_ = {"x", "y", "z", "yaw"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_grasp_carry_model() { return std::make_unique<GraspCarry>(); }

}  // namespace lsp::planner
