#pragma once
// OperatorModel: how one kind of operator (geometry.json "kind") moves the long-horizon configuration
// — the subgoal variables it frees, the skill segments it evaluates, and `apply`: the kinematics of
// the step, the skill state of each segment (through the skill record's Γ) and its switch-constraint
// violations — and `execute`: how a step of the kind runs on a robot. One model per kind, each in its
// own file, registered by kind name.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/domain/scene.hpp"
#include "common/skills/registry.hpp"
#include "common/tt/grid.hpp"
#include "planner/core/operators/step_robot.hpp"

namespace lsp::planner {

struct OperatorSpec;
using Scene = domain::Scene;

/// How a slot's value is set when it is not a decision variable.
enum class SlotRule : int { free = 0, keep, flush_wall, edge };

/// The inequality switch constraints geometry.json may list (a bit each).
enum SwitchFlag : unsigned {
  kOnTable = 1, kClearWall = 2, kFlushWall = 4, kOverhang = 8, kReach = 16, kToolOnTable = 32
};
/// The flag of a constraint name; throws std::invalid_argument naming the allowed names.
SwitchFlag switch_flag(const std::string& name);
/// "on_table, clear_wall, flush_wall, overhang, reach, tool_on_table".
const std::vector<std::string>& switch_constraint_names();

class OperatorModel;

/// One step of a skeleton, bound to its decision variables and its skill.
struct StepBinding {
  const OperatorSpec* spec = nullptr;
  const OperatorModel* model = nullptr;
  const skills::SkillRecord* skill = nullptr;
  /// Column in z of each slot (-1: set by its rule), and the rule.
  int column[4] = {-1, -1, -1, -1};
  SlotRule rule[4] = {SlotRule::keep, SlotRule::keep, SlotRule::keep, SlotRule::keep};
  unsigned flags = 0;
  /// OperatorSpec::ee_after == "behind", OperatorSpec::grasp == "side" (read once, not per sample).
  bool ee_behind = false, side_grasp = false;
  /// Index of each of the step's segments in the skeleton's segment list.
  std::vector<int> segments;

  double var(int slot, const double* z, double keep) const { return column[slot] >= 0 ? z[column[slot]] : keep; }
  bool has(SwitchFlag f) const { return (flags & f) != 0; }
};

/// Bounds of a segment's trained skill box (per skill-state column).
struct SegmentBox {
  Eigen::VectorXd lo, hi;
};

/// Where apply writes: row p of states[seg], for seg in the step's segments.
struct SegmentRows {
  std::vector<tt::PointBatch>& states;
  Eigen::Index row;
  double* at(int seg) const { return &states[static_cast<std::size_t>(seg)](row, 0); }
};

class OperatorModel {
 public:
  virtual ~OperatorModel() = default;
  /// The kind name geometry.json uses.
  virtual const std::string& kind() const = 0;
  /// Subgoal slot names, in slot order (at most 4).
  virtual const std::vector<std::string>& variables() const = 0;
  /// Skill segments per step (a pick approaches the grasp, then carries).
  virtual int segments() const { return 1; }
  /// Long-horizon degrees of freedom the skill it runs must map (SkillRecord::world_dims).
  virtual int skill_world_dims() const = 0;
  /// Whether it moves the tool (the domain must have one).
  virtual bool needs_tool() const { return false; }
  /// What geometry.json got wrong about an operator of this kind beyond its slot names: the field
  /// under the operator (".vars.beta_goal") and what is wrong; nothing when the spec is fine.
  struct Problem {
    std::string field, message;
  };
  virtual std::optional<Problem> check(const OperatorSpec& spec) const;
  /// Moves configuration x through the step with decision row z, writes the skill state of each of
  /// the step's segments and adds the switch-constraint violation (m or rad) to *violation.
  virtual void apply(const StepBinding& step, const Scene& scene, const std::vector<SegmentBox>& boxes, const double* z,
                     double* x, const SegmentRows& out, double* violation) const = 0;
  /// Executes one step of this kind on `robot`: its segments, their world goals (re-anchored to where
  /// the object or hook really is) and the gripper, from the configurations planned before and after
  /// the step (planner layout).
  virtual void execute(StepRobot& robot, const Scene& scene, const Eigen::VectorXd& planned_before,
                       const Eigen::VectorXd& planned_after) const = 0;
};

/// The model of `kind`; throws std::invalid_argument naming the kind and the allowed kinds.
const OperatorModel& operator_model(const std::string& kind);
/// Every registered kind, in registration order.
std::vector<std::string> operator_kinds();

}  // namespace lsp::planner
