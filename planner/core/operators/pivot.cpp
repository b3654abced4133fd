// pivot: rotate the object about its floor edge against the wall by beta_goal (roll or pitch,
// whichever axis the flush face turns about). Constraint flush_wall: the box must be against the wall
// with a face parallel to it before it pivots.

#include <cmath>

#include "common/skills/pivot.hpp"
#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class Pivot final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 1; }

  std::optional<Problem> check(const OperatorSpec& spec) const override {
    if (spec.vars.at("beta_goal").kind == VarSpec::Kind::rule) return Problem{".vars.beta_goal", "pivot needs a range or values for beta_goal"};
    return std::nullopt;
  }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>&, const double* z, double* x, const SegmentRows& out,
             double* violation) const override {
    const Eigen::Vector3d& size = sc.object_size;
    double viol = 0.0;
    const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
    // Quarter turn of the yaw the box was pushed to: which face is against the wall.
    const double q = x[kOyaw] / kHalfPi;
    const double qr = std::round(q);
    int quad = static_cast<int>(qr) % 4;
    if (quad < 0) quad += 4;
    if (st.has(kFlushWall)) viol += std::abs(x[kOy] - (sc.wall_y - ext(1))) + std::abs(q - qr) * kHalfPi;
    const double beta = st.var(0, z, kHalfPi);
    // World rotation Rx(beta) (top tips away from the wall) left-multiplying Rz(yaw) of a flat box,
    // written back in roll-pitch-yaw for the four flush yaws: Rx(b) Rz(k pi/2) = Rz(k pi/2) R(axis_k, b).
    switch (quad) {
      case 0: x[kOroll] += beta; break;
      case 1: x[kOpitch] -= beta; break;
      case 2: x[kOroll] -= beta; break;
      default: x[kOpitch] += beta; break;
    }
    const Eigen::Vector2d c = skills::pivot_box_centre(beta, ext(1), ext(2));
    x[kOy] = sc.wall_y - c(0);
    x[kOz] = sc.table_z + c(1);
    // The skill starts from a box on its face (beta = 0) and regulates to beta_goal.
    const double on_face = 0.0;
    st.skill->gamma(&on_face, &beta, out.at(st.segments[0]));
    const Eigen::Vector3d next = half_extents(size, x[kOroll], x[kOpitch], x[kOyaw]);
    x[kEx] = x[kOx], x[kEy] = x[kOy], x[kEz] = x[kOz] + next(2);
    x[kEroll] = 0.0, x[kEpitch] = 0.0, x[kEyaw] = x[kOyaw];
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene&, const Eigen::VectorXd& before, const Eigen::VectorXd& after) const override {
    skills::SegmentGoal goal;
    goal.beta_goal = skills::rotation_about_x(pose6(before.data() + kOx), pose6(after.data() + kOx));
    goal.pivot_start = robot.object_at_start();
    robot.segment(goal, Approach::skill_contact);
  }

 private:
  std::string kind_ = "pivot";
  std::vector<std::string> vars_ = {"beta_goal"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_pivot_model() { return std::make_unique<Pivot>(); }

}  // namespace lsp::planner
