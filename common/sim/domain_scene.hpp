#pragma once
// The MuJoCo scene of a domain: a SceneSpec from the domain's scene (common/domain), the hand's
// workspace box and the physics section, so the planner (from its DomainGeometry) and the trainer
// (from geometry.json itself, it links no planner) build the same scene.

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/domain/scene.hpp"
#include "common/sim/scene.hpp"

namespace lsp::sim {

/// The scene of domain `name`: table (cut at the table edge, if any), wall, object and hook sizes,
/// the hand's workspace (x, y, z, m) and the arm's reach (the planner's plus physics.reach_margin).
/// `source` names the file in errors. Throws std::invalid_argument for a bad physics section.
SceneSpec domain_scene(const domain::Scene& scene, const std::string& name, bool has_tool, const Eigen::Vector3d& hand_lo,
                       const Eigen::Vector3d& hand_hi, const nlohmann::json& physics, const std::string& source);

/// The same from a domain's geometry.json (its scene, has_tool, workspace.end_effector and physics).
/// Throws std::invalid_argument naming the file and the field.
SceneSpec domain_scene_file(const std::filesystem::path& geometry_json);

}  // namespace lsp::sim
