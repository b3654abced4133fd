#include "planner/core/symbolic_start.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>

#include "common/skills/frames.hpp"
#include "common/skills/skill.hpp"

namespace lsp::planner {
namespace {


struct Probe {
  const DomainGeometry& g;
  const Eigen::VectorXd& x;
  const std::string& part;
  double tol;
};

// Half extents of the object along the world axes in its current orientation.
Eigen::Vector3d object_half_extents(const Probe& p) {
  return 0.5 * (skills::rotation_rpy(p.x(kOroll), p.x(kOpitch), p.x(kOyaw)).cwiseAbs() * p.g.scene.object_size);
}

// Distance from the robot base to the object's centre, or to the nearest point of the hook's handle
// (it runs hook_handle along tool +x from the corner).
StartFact within_reach(const Probe& p) {
  const Scene& s = p.g.scene;
  double d = 0.0;
  std::string what;
  if (p.part == "tool") {
    const Eigen::Vector2d a(p.x(kTx), p.x(kTy));
    const Eigen::Vector2d u(std::cos(p.x(kTyaw)), std::sin(p.x(kTyaw)));
    const Eigen::Vector2d base(s.base_x, s.base_y);
    const double t = std::clamp((base - a).dot(u), 0.0, s.hook_handle);
    d = (a + t * u - base).norm();
    what = "the nearest point of the hook's handle";
  } else {
    d = std::hypot(p.x(kOx) - s.base_x, p.x(kOy) - s.base_y);
    what = "the object";
  }
  const bool holds = d <= s.reach + p.tol;
  return {"", holds, fmt::format("{} is {:.3f} m from the robot base, {} the {:.3f} m reach", what, d, holds ? "within" : "beyond", s.reach)};
}

StartFact resting_on_table(const Probe& p) {
  const Scene& s = p.g.scene;
  const double rest = s.table_z + object_half_extents(p)(2);
  const double ox = p.x(kOx), oy = p.x(kOy), lift = p.x(kOz) - rest;
  const bool over = ox >= s.table_x_lo - p.tol && ox <= s.table_x_hi + p.tol && oy >= s.table_y_lo - p.tol && oy <= s.table_y_hi + p.tol;
  const bool holds = over && std::abs(lift) <= p.tol;
  std::string why = over ? fmt::format("the object's centre ({:.3f}, {:.3f}) is over the table", ox, oy)
                         : fmt::format("the object's centre ({:.3f}, {:.3f}) is off the table x in [{:.3f}, {:.3f}], y in [{:.3f}, {:.3f}]", ox,
                                       oy, s.table_x_lo, s.table_x_hi, s.table_y_lo, s.table_y_hi);
  why += fmt::format(" and {:.3f} m {} its resting height {:.3f} m", std::abs(lift), lift >= 0 ? "above" : "below", rest);
  return {"", holds, why};
}

// Distance of an angle to the nearest quarter turn, rad.
double off_quarter(double a) { return std::abs(skills::wrap_angle(a - std::round(a / (0.5 * kPi)) * 0.5 * kPi)); }

StartFact flush_with_wall(const Probe& p) {
  const Scene& s = p.g.scene;
  const double gap = s.wall_y - (p.x(kOy) + object_half_extents(p)(1));
  const double twist = off_quarter(p.x(kOyaw));
  const bool holds = std::abs(gap) <= p.tol && twist <= p.tol;
  return {"", holds, fmt::format("the object's side is {:.3f} m from the wall at y = {:.3f} and its yaw {:.3f} rad from a face parallel to it", gap,
                                 s.wall_y, twist)};
}

StartFact overhangs_edge(const Probe& p) {
  const Scene& s = p.g.scene;
  const double over = p.x(kOx) + object_half_extents(p)(0) - s.edge_x;
  const bool holds = over >= s.min_overhang - p.tol;
  return {"", holds, fmt::format("the object reaches {:.3f} m past the table edge at x = {:.3f}; a side grasp needs {:.3f} m", over, s.edge_x,
                                 s.min_overhang)};
}

StartFact on_a_side(const Probe& p) {
  const auto from_quarter = [](double a) { return std::abs(std::abs(skills::wrap_angle(a)) - 0.5 * kPi); };
  const double r = from_quarter(p.x(kOroll)), q = from_quarter(p.x(kOpitch));
  const bool holds = std::min(r, q) <= p.tol;
  return {"", holds, fmt::format("roll {:.3f} and pitch {:.3f} rad are {:.3f} and {:.3f} rad from a quarter turn", p.x(kOroll), p.x(kOpitch), r, q)};
}

struct TestEntry {
  std::function<StartFact(const Probe&)> eval;
  /// Empty if the test applies to the geometry, else why not.
  std::function<std::string(const DomainGeometry&, const std::string& part)> applies;
};

const std::map<std::string, TestEntry>& test_table() {
  static const std::map<std::string, TestEntry> r{
      {"within_reach", {within_reach, [](const DomainGeometry& g, const std::string& part) {
         if (part == "tool" && !g.has_tool) return std::string("part \"tool\": domain has no tool");
         return g.scene.reach < 1e9 ? std::string() : std::string("the scene has no reach");
       }}},
      {"resting_on_table", {resting_on_table, [](const DomainGeometry&, const std::string&) { return std::string(); }}},
      {"flush_with_wall", {flush_with_wall, [](const DomainGeometry& g, const std::string&) {
         return g.scene.has_wall ? std::string() : std::string("the scene has no wall");
       }}},
      {"overhangs_edge", {overhangs_edge, [](const DomainGeometry& g, const std::string&) {
         return g.scene.has_edge ? std::string() : std::string("the scene has no table edge");
       }}},
      {"on_a_side", {on_a_side, [](const DomainGeometry&, const std::string&) { return std::string(); }}},
  };
  return r;
}

std::string joined_tests() {
  std::string s;
  for (const auto& t : start_tests()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

}  // namespace

std::vector<std::string> start_tests() {
  std::vector<std::string> out;
  for (const auto& [name, entry] : test_table()) out.push_back(name);
  return out;
}

StartRules parse_start_rules(const nlohmann::json& j, const pddl::Task& task, const DomainGeometry& geometry, const std::string& source) {
  if (!j.is_object() || !j.contains("atoms") || !j["atoms"].is_object())
    throw std::invalid_argument(source + ": expected an object with \"atoms\": {\"(Atom args)\": {\"test\": ...}}");
  StartRules rules;
  for (const auto& [atom, spec] : j["atoms"].items()) {
    const std::string field = source + ": atoms." + atom;
    if (!spec.is_object() || !spec.contains("test") || !spec["test"].is_string())
      throw std::invalid_argument(field + ": expected {\"test\": NAME[, \"part\": \"object\"|\"tool\"]}; tests: " + joined_tests());
    for (const auto& [k, v] : spec.items())
      if (k != "test" && k != "part" && k != "comment") throw std::invalid_argument(field + "." + k + ": unknown key; allowed: test, part, comment");
    StartAtom a;
    a.atom = atom;
    a.test = spec["test"].get<std::string>();
    const auto it = test_table().find(a.test);
    if (it == test_table().end()) throw std::invalid_argument(field + ".test: unknown test '" + a.test + "'; known: " + joined_tests());
    if (spec.contains("part")) {
      if (!spec["part"].is_string() || (spec["part"] != "object" && spec["part"] != "tool"))
        throw std::invalid_argument(field + ".part: expected \"object\" or \"tool\", got " + spec["part"].dump());
      a.part = spec["part"].get<std::string>();
    }
    const std::string why = it->second.applies(geometry, a.part);
    if (!why.empty()) throw std::invalid_argument(field + ": test " + a.test + " does not apply: " + why);
    const pddl::SymbolicState s = task.state_from_atoms({atom}, field);
    for (std::size_t i = 0; i < task.num_atoms() && a.index < 0; ++i)
      if (s.test(i)) a.index = static_cast<int>(i);
    rules.atoms.push_back(std::move(a));
  }
  return rules;
}

StartRules load_start_rules(const std::filesystem::path& path, const pddl::Task& task, const DomainGeometry& geometry) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument(path.string() + ": not valid JSON");
  return parse_start_rules(j, task, geometry, path.string());
}

std::vector<StartFact> derive_start_facts(const StartRules& rules, const DomainGeometry& geometry, const Eigen::VectorXd& x) {
  if (x.size() != geometry.dims())
    throw std::invalid_argument("derive_start_facts: configuration has " + std::to_string(x.size()) + " entries; domain " + geometry.domain +
                                " needs " + std::to_string(geometry.dims()));
  std::vector<StartFact> out;
  for (const auto& a : rules.atoms) {
    StartFact f = test_table().at(a.test).eval(Probe{geometry, x, a.part, geometry.success_error});
    f.atom = a.atom;
    out.push_back(std::move(f));
  }
  return out;
}

pddl::SymbolicState apply_start_facts(const StartRules& rules, const std::vector<StartFact>& facts, pddl::SymbolicState base) {
  for (std::size_t i = 0; i < rules.atoms.size() && i < facts.size(); ++i) {
    if (facts[i].holds) base.set(static_cast<std::size_t>(rules.atoms[i].index));
    else base.reset(static_cast<std::size_t>(rules.atoms[i].index));
  }
  return base;
}

}  // namespace lsp::planner
