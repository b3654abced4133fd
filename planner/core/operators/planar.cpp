// planar: push or pull the object in SE(2) on the table to the subgoal (x, y, yaw). Rules: x "edge"
// (overhang the table edge), y "flush_wall" (against the wall). A skill with contact columns (push)
// gets the pusher's face, gap and position along the face from where the end effector is.

#include <algorithm>
#include <cmath>

#include "planner/core/geometry.hpp"
#include "planner/core/operators/kinematics.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {

using namespace kinematics;

class Planar final : public OperatorModel {
 public:
  const std::string& kind() const override { return kind_; }
  const std::vector<std::string>& variables() const override { return vars_; }
  int skill_world_dims() const override { return 3; }

  void apply(const StepBinding& st, const Scene& sc, const std::vector<SegmentBox>& boxes, const double* z, double* x,
             const SegmentRows& out, double* violation) const override {
    const Eigen::Vector3d& size = sc.object_size;
    double viol = 0.0;
    const Eigen::Vector3d start(x[kOx], x[kOy], x[kOyaw]);
    const double yaw = skills::wrap_angle(st.var(2, z, x[kOyaw]));
    const Eigen::Vector3d ext = half_extents(size, x[kOroll], x[kOpitch], yaw);
    double gx = st.var(0, z, x[kOx]);
    double gy = st.var(1, z, x[kOy]);
    if (st.rule[0] == SlotRule::edge) gx = sc.edge_x - ext(0) + sc.edge_overhang;
    if (st.rule[1] == SlotRule::flush_wall) gy = sc.wall_y - ext(1);
    const Eigen::Vector3d goal(gx, gy, yaw);
    if (st.has(kOnTable)) viol += table_violation(sc, gx, gy);
    if (st.has(kClearWall)) viol += hinge(gy + ext(1) + sc.wall_clearance - sc.wall_y);
    double* S = out.at(st.segments[0]);
    st.skill->gamma(start.data(), goal.data(), S);
    if (!st.skill->contact_columns.empty()) {
      // Pusher contact from the end effector, in the start slider frame: the face it is behind,
      // its gap and position along that face, clamped into the trained box (getting there is a
      // free-space move that no skill value covers).
      const Eigen::Vector3d r = skills::se2_in_frame(Eigen::Vector3d(x[kEx], x[kEy], 0.0), start);
      int face = 0;
      double best = -1e300;
      for (int f = 0; f < 4; ++f) {
        const double a = f * kHalfPi;
        const double behind = -(r(0) * std::cos(a) + r(1) * std::sin(a));
        if (behind > best) best = behind, face = f;
      }
      const double a = face * kHalfPi;
      const double px = r(0) * std::cos(a) + r(1) * std::sin(a);
      const double py = -r(0) * std::sin(a) + r(1) * std::cos(a);
      const double h = (face % 2 == 0) ? 0.5 * size(0) : 0.5 * size(1);
      const SegmentBox& box = boxes[static_cast<std::size_t>(st.segments[0])];
      const std::vector<int>& c = st.skill->contact_columns;  // gap, p_y, face
      S[c[0]] = std::clamp(-px - h - sc.pusher_radius, box.lo(c[0]), box.hi(c[0]));
      S[c[1]] = std::clamp(py, box.lo(c[1]), box.hi(c[1]));
      S[c[2]] = face;
    }
    x[kOx] = gx, x[kOy] = gy, x[kOyaw] = yaw;
    x[kOz] = sc.table_z + ext(2);
    if (st.ee_behind) {
      // The pusher ends on the face whose push direction best matches the displacement.
      const double dx = gx - start(0), dy = gy - start(1);
      int face = 0;
      double best = -1e300;
      for (int f = 0; f < 4; ++f) {
        const double a = yaw + f * kHalfPi;
        const double along = dx * std::cos(a) + dy * std::sin(a);
        if (along > best) best = along, face = f;
      }
      const double a = yaw + face * kHalfPi;
      const double h = ((face % 2 == 0) ? 0.5 * size(0) : 0.5 * size(1)) + sc.pusher_radius;
      x[kEx] = gx - h * std::cos(a), x[kEy] = gy - h * std::sin(a), x[kEz] = x[kOz];
    } else {
      x[kEx] = gx, x[kEy] = gy, x[kEz] = x[kOz] + ext(2);
    }
    x[kEroll] = 0.0, x[kEpitch] = 0.0, x[kEyaw] = yaw;
    *violation += viol;
  }

  void execute(StepRobot& robot, const Scene&, const Eigen::VectorXd&, const Eigen::VectorXd& after) const override {
    skills::SegmentGoal goal;
    goal.body = skills::SegmentGoal::Body::object;
    goal.planar << after(kOx), after(kOy), after(kOyaw);
    goal.rest << after(kOroll), after(kOpitch);
    robot.segment(goal, Approach::skill_contact);
  }

 private:
  std::string kind_ = "planar";
  std::vector<std::string> vars_ = {"x", "y", "yaw"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_planar_model() { return std::make_unique<Planar>(); }

}  // namespace lsp::planner
