#pragma once
// PhysicsSpec: the physical constants a simulated scene needs that the planning geometry does not give
// (masses, contact frictions, the hand's stiffness, reach and speed limits, the execution thresholds),
// read from the "physics" section of models/domains/<name>/geometry.json. Every entry there is
// {"value": v, "unit": "...", "source": "..."}: the unit must be the one listed here, the value inside
// the listed range, and the source says where the number comes from.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lsp::sim {

struct PhysicsSpec {
  /// Physics step, s (MuJoCo timestep); the policy runs every control_period_s.
  double timestep_s = 0.002;
  double control_period_s = 0.01;
  /// Iterations of MuJoCo's no-slip solver after the main one (0: off). Soft contacts otherwise let a
  /// held body creep in the pads under a steady load (a hook twisting, a side-grasped cube tilting).
  double noslip_iterations = 10;
  /// Masses, kg.
  double object_mass_kg = 0.5;
  double hook_mass_kg = 0.2;
  /// Coulomb coefficients per contact pair (dimensionless).
  double friction_table_object = 0.35;
  double friction_object_wall = 0.2;
  double friction_finger_object = 0.8;
  double friction_finger_hook = 0.8;
  double friction_hook_table = 0.3;
  double friction_hook_object = 0.3;
  /// Hand impedance: translational stiffness N/m and damping N s/m, rotational N m/rad and N m s/rad.
  double hand_stiffness = 5000.0;
  double hand_damping = 150.0;
  double hand_rot_stiffness = 50.0;
  double hand_rot_damping = 2.0;
  /// Force the closed gripper squeezes with, N; force the finger presses an object down with to drag it
  /// (pull), N; widest finger opening (each finger from the centre), m.
  double grip_force_n = 30.0;
  double press_force_n = 12.0;
  double finger_open_m = 0.08;
  /// Hand speed limits: linear m/s, angular rad/s (skill commands and transfers are clipped to them).
  double max_speed = 0.25;
  double max_rate = 1.5;
  /// Transfer moves between skills: height above the tallest object the hand lifts to, m; distance the
  /// hand backs off along its approach axis before a grasp or a placement, m; transfer speed, m/s.
  double clearance_m = 0.06;
  double approach_distance_m = 0.08;
  /// Distance a pusher backs off a face, away from the object, before it lifts for a transfer, m.
  double backoff_m = 0.01;
  double transfer_speed = 0.15;
  /// After a plan step, replan when the observed configuration is further than this from the planned
  /// subgoal (mixed m / rad norm over the coordinates the step moves).
  double replan_error = 0.03;
  /// How far the hand reaches beyond the planner's reach bound (the scene's reach), m: a plan may put
  /// what the hand must reach next right at the bound, and a step ends anywhere within its skill's
  /// success region of its subgoal.
  double reach_margin_m = 0.0;

  /// The entries as {"key": {"value", "unit", "source"}} (what geometry.json holds).
  nlohmann::json to_json() const;
  /// Sources per key as read (defaults: "LSP default").
  std::vector<std::pair<std::string, std::string>> sources;
};

/// Parses a "physics" section (`source` names the file in errors). Absent keys keep their defaults.
/// Throws std::invalid_argument naming source, key and the problem (unknown key, wrong unit, value out
/// of range, missing value or source).
PhysicsSpec parse_physics(const nlohmann::json& section, const std::string& source = "geometry.json");

}  // namespace lsp::sim
