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

 private:
  std::string kind_ = "tool_grasp";
  std::vector<std::string> vars_ = {"s"};
};

}  // namespace

std::unique_ptr<OperatorModel> make_tool_grasp_model() { return std::make_unique<ToolGrasp>(); }

}  // namespace lsp::planner
