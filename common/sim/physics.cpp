#include "common/sim/physics.hpp"

#include <cmath>
#include <stdexcept>

namespace lsp::sim {
namespace {

// One documented entry: key, unit, allowed range and where it lives in PhysicsSpec.
struct Entry {
  const char* key;
  const char* unit;
  double lo, hi;
  double PhysicsSpec::*field;
};

const Entry kEntries[] = {
    {"timestep", "s", 1e-4, 0.01, &PhysicsSpec::timestep_s},
    {"control_period", "s", 1e-3, 0.1, &PhysicsSpec::control_period_s},
    {"noslip_iterations", "1", 0.0, 100.0, &PhysicsSpec::noslip_iterations},
    {"object_mass", "kg", 1e-3, 50.0, &PhysicsSpec::object_mass_kg},
    {"hook_mass", "kg", 1e-3, 50.0, &PhysicsSpec::hook_mass_kg},
    {"friction_table_object", "1", 0.0, 5.0, &PhysicsSpec::friction_table_object},
    {"friction_object_wall", "1", 0.0, 5.0, &PhysicsSpec::friction_object_wall},
    {"friction_finger_object", "1", 0.0, 5.0, &PhysicsSpec::friction_finger_object},
    {"friction_finger_hook", "1", 0.0, 5.0, &PhysicsSpec::friction_finger_hook},
    {"friction_hook_table", "1", 0.0, 5.0, &PhysicsSpec::friction_hook_table},
    {"friction_hook_object", "1", 0.0, 5.0, &PhysicsSpec::friction_hook_object},
    {"hand_stiffness", "N/m", 10.0, 1e6, &PhysicsSpec::hand_stiffness},
    {"hand_damping", "N s/m", 0.0, 1e5, &PhysicsSpec::hand_damping},
    {"hand_rot_stiffness", "N m/rad", 0.1, 1e4, &PhysicsSpec::hand_rot_stiffness},
    {"hand_rot_damping", "N m s/rad", 0.0, 1e3, &PhysicsSpec::hand_rot_damping},
    {"grip_force", "N", 0.1, 500.0, &PhysicsSpec::grip_force_n},
    {"press_force", "N", 0.0, 500.0, &PhysicsSpec::press_force_n},
    {"finger_open", "m", 0.01, 0.5, &PhysicsSpec::finger_open_m},
    {"max_speed", "m/s", 1e-3, 5.0, &PhysicsSpec::max_speed},
    {"max_rate", "rad/s", 1e-3, 20.0, &PhysicsSpec::max_rate},
    {"clearance", "m", 0.0, 1.0, &PhysicsSpec::clearance_m},
    {"approach_distance", "m", 0.0, 1.0, &PhysicsSpec::approach_distance_m},
    {"backoff", "m", 0.0, 0.2, &PhysicsSpec::backoff_m},
    {"transfer_speed", "m/s", 1e-3, 5.0, &PhysicsSpec::transfer_speed},
    {"replan_error", "m/rad", 1e-4, 10.0, &PhysicsSpec::replan_error},
    {"reach_margin", "m", 0.0, 1.0, &PhysicsSpec::reach_margin_m},
};

std::string allowed_keys() {
  std::string s;
  for (const auto& e : kEntries) s += (s.empty() ? "" : ", ") + std::string(e.key);
  return s;
}

}  // namespace

nlohmann::json PhysicsSpec::to_json() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& e : kEntries) {
    std::string src = "LSP default";
    for (const auto& [k, s] : sources)
      if (k == e.key) src = s;
    out[e.key] = {{"value", this->*e.field}, {"unit", e.unit}, {"source", src}};
  }
  return out;
}

PhysicsSpec parse_physics(const nlohmann::json& section, const std::string& source) {
  PhysicsSpec p;
  if (section.is_null()) return p;
  if (!section.is_object()) throw std::invalid_argument(source + ": physics: expected an object");
  for (const auto& [key, v] : section.items()) {
    if (key == "comment") continue;
    const Entry* e = nullptr;
    for (const auto& c : kEntries)
      if (key == c.key) e = &c;
    const std::string f = source + ": physics." + key;
    if (!e) throw std::invalid_argument(f + ": unknown key; allowed: " + allowed_keys());
    if (!v.is_object() || !v.contains("value") || !v["value"].is_number())
      throw std::invalid_argument(f + ": expected {\"value\": number, \"unit\": \"" + e->unit + "\", \"source\": text}");
    if (!v.contains("unit") || v["unit"] != e->unit)
      throw std::invalid_argument(f + ".unit: expected \"" + std::string(e->unit) + "\", got " + (v.contains("unit") ? v["unit"].dump() : "nothing"));
    if (!v.contains("source") || !v["source"].is_string() || v["source"].get<std::string>().empty())
      throw std::invalid_argument(f + ".source: missing; say where the value comes from");
    const double x = v["value"].get<double>();
    if (!std::isfinite(x) || x < e->lo || x > e->hi)
      throw std::invalid_argument(f + ".value: " + v["value"].dump() + " is outside [" + nlohmann::json(e->lo).dump() + ", " +
                                  nlohmann::json(e->hi).dump() + "]");
    p.*(e->field) = x;
    p.sources.emplace_back(key, v["source"].get<std::string>());
  }
  if (p.control_period_s < p.timestep_s)
    throw std::invalid_argument(source + ": physics.control_period: must be >= physics.timestep");
  return p;
}

}  // namespace lsp::sim
