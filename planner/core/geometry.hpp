#pragma once
// DomainGeometry: the geometric half of a domain (models/domains/<name>/geometry.json) — the scene
// (table, wall, edge, robot reach, object and hook dimensions), the long-horizon configuration layout,
// the workspace used to validate requests, and one OperatorSpec per PDDL action: which skill it runs,
// which subgoal decision variables it frees, and which switch constraints tie its subgoal to the scene.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/domain/scene.hpp"

namespace lsp::planner {

/// Coordinates of the long-horizon configuration x̄: object SE(3), end effector SE(3), tool SE(2) (PM).
/// Orientations are roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll); an end effector with zero roll and
/// pitch points its gripper straight down.
enum Coord : int {
  kOx = 0, kOy, kOz, kOroll, kOpitch, kOyaw,
  kEx, kEy, kEz, kEroll, kEpitch, kEyaw,
  kTx, kTy, kTyaw
};
/// Configuration sizes without and with the tool.
inline constexpr int kDimsNoTool = 12;
inline constexpr int kDimsTool = 15;

/// Whether coordinate c is an angle (wrapped differences, (-pi, pi]).
bool is_angle(int c);
/// "object.x", "end_effector.yaw", "tool.y", ...
std::string coord_name(int c);

/// One subgoal coordinate an operator frees, or the rule that fixes it.
struct VarSpec {
  enum class Kind { none, range, values, rule };
  Kind kind = Kind::none;
  /// range: [lo, hi] (m or rad, lo <= hi).
  double lo = 0.0;
  double hi = 0.0;
  /// values: the categorical values (at least one).
  std::vector<double> values;
  /// rule: the name of the equality switch constraint (flush_wall, edge, keep).
  std::string rule;
};

class OperatorModel;

struct OperatorSpec {
  /// The PDDL action name this spec is for.
  std::string action;
  /// How it moves the configuration: a kind name of planner/core/operators/ (planar, pivot,
  /// grasp_carry, tool_grasp, tool_place, tool_pull, tool_release) and its model.
  std::string kind;
  const OperatorModel* model = nullptr;
  /// Registered skill it runs (common/skills/registry.hpp).
  std::string skill;
  /// Decision variables / rules by name: the kind's variables (OperatorModel::variables()).
  std::map<std::string, VarSpec> vars;
  /// Inequality switch constraints (penalised, and a solution must satisfy them):
  /// on_table, clear_wall, flush_wall, overhang, reach, tool_on_table.
  std::vector<std::string> constraints;
  /// planar: where the end effector ends ("behind": pusher on the face that pushed; "on_top": on top of the object).
  std::string ee_after = "on_top";
  /// grasp_carry: "top" (gripper down, object yaw) or "side" (gripper horizontal from +x, pitch = side_pitch).
  std::string grasp = "top";
};

/// The scene constants (SI units): geometry.json's scene, parsed by common/domain.
using Scene = domain::Scene;

struct DomainGeometry {
  std::string domain;
  bool has_tool = false;
  Scene scene;
  /// Default initial configuration (dims() entries).
  Eigen::VectorXd initial;
  /// Workspace box per coordinate (targets and initial configurations must lie inside).
  Eigen::VectorXd workspace_lo, workspace_hi;
  /// A rollout reaches the target when its final error is below this (m / rad mixed L2 norm), > 0.
  double success_error = 0.05;
  /// Operator specs by PDDL action name.
  std::map<std::string, OperatorSpec> operators;
  /// The "physics" section as written (masses, frictions, hand limits for simulated execution; read by
  /// common/sim's parse_physics, not by the planner).
  nlohmann::json physics = nlohmann::json::object();

  int dims() const { return has_tool ? kDimsTool : kDimsNoTool; }
  /// The spec of a lifted action; throws std::invalid_argument naming it and the known ones.
  const OperatorSpec& op(const std::string& action) const;
};

/// Builds the geometry from its JSON; `source` names the file in errors. Throws std::invalid_argument
/// naming the source, the field, the bad value and the allowed values.
DomainGeometry parse_geometry(const nlohmann::json& j, const std::string& source = "geometry.json");
/// Reads and parses a geometry.json file.
DomainGeometry load_geometry(const std::filesystem::path& path);

}  // namespace lsp::planner
