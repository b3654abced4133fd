#include "planner/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/base/angles.hpp"
#include "common/base/numbers.hpp"
#include "common/base/text.hpp"
#include "common/skills/registry.hpp"
#include "planner/core/operators/operator_model.hpp"

namespace lsp::planner {
namespace {


[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& what) {
  throw std::invalid_argument(source + ": " + field + ": " + what);
}

std::string dump(const nlohmann::json& v) { return v.dump(); }

double number(const nlohmann::json& v, const std::string& source, const std::string& field) {
  if (!v.is_number()) fail(source, field, "expected a number, got " + dump(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(source, field, "must be finite");
  return x;
}

Eigen::VectorXd vec(const nlohmann::json& v, int n, const std::string& source, const std::string& field) {
  if (!v.is_array() || static_cast<int>(v.size()) != n)
    fail(source, field, "expected an array of " + std::to_string(n) + " numbers, got " + dump(v));
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    out(i) = parse_number_json(v[i], source + ": " + f);
  }
  return out;
}

VarSpec parse_var(const nlohmann::json& v, const std::string& source, const std::string& field) {
  if (!v.is_object()) fail(source, field, "expected an object with one of range, values, rule");
  VarSpec s;
  int n = 0;
  if (v.contains("range")) {
    ++n;
    const Eigen::VectorXd r = vec(v["range"], 2, source, field + ".range");
    if (!(r(0) <= r(1))) fail(source, field + ".range", "needs lo <= hi, got " + dump(v["range"]));
    s.kind = VarSpec::Kind::range;
    s.lo = r(0);
    s.hi = r(1);
  }
  if (v.contains("values")) {
    ++n;
    const auto& a = v["values"];
    if (!a.is_array() || a.empty()) fail(source, field + ".values", "expected a non-empty array, got " + dump(a));
    s.kind = VarSpec::Kind::values;
    for (std::size_t i = 0; i < a.size(); ++i)
      s.values.push_back(parse_number_json(a[i], source + ": " + field + ".values[" + std::to_string(i) + "]"));
  }
  if (v.contains("rule")) {
    ++n;
    if (!v["rule"].is_string()) fail(source, field + ".rule", "expected a string");
    s.kind = VarSpec::Kind::rule;
    s.rule = v["rule"].get<std::string>();
    static const std::set<std::string> rules{"flush_wall", "edge", "keep"};
    if (!rules.count(s.rule)) fail(source, field + ".rule", "unknown rule '" + s.rule + "'; allowed: flush_wall, edge, keep");
  }
  if (n != 1) fail(source, field, "needs exactly one of range, values, rule");
  return s;
}

}  // namespace

bool is_angle(int c) { return c == kOroll || c == kOpitch || c == kOyaw || c == kEroll || c == kEpitch || c == kEyaw || c == kTyaw; }

std::string coord_name(int c) {
  static const char* names[] = {"object.x",         "object.y",         "object.z",       "object.roll",
                                "object.pitch",     "object.yaw",       "end_effector.x", "end_effector.y",
                                "end_effector.z",   "end_effector.roll", "end_effector.pitch", "end_effector.yaw",
                                "tool.x",           "tool.y",           "tool.yaw"};
  return (c >= 0 && c < kDimsTool) ? names[c] : "coord[" + std::to_string(c) + "]";
}

const OperatorSpec& DomainGeometry::op(const std::string& action) const {
  const auto it = operators.find(action);
  if (it == operators.end()) {
    std::vector<std::string> known;
    for (const auto& [k, v] : operators) known.push_back(k);
    throw std::invalid_argument("domain " + domain + ": no geometric spec for operator '" + action + "'; known: " + join(known, ", ", "(none)"));
  }
  return it->second;
}

DomainGeometry parse_geometry(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) fail(source, "(root)", "expected a JSON object");
  static const std::set<std::string> top{"domain", "has_tool", "scene", "initial", "workspace", "success_error", "operators", "physics", "comment"};
  for (const auto& [k, v] : j.items())
    if (!top.count(k))
      fail(source, k, "unknown field; allowed: domain, has_tool, scene, initial, workspace, success_error, operators, physics, comment");
  DomainGeometry g;
  if (j.contains("physics")) {
    if (!j["physics"].is_object()) fail(source, "physics", "expected an object");
    g.physics = j["physics"];
  }
  if (!j.contains("domain") || !j["domain"].is_string()) fail(source, "domain", "missing or not a string");
  g.domain = j["domain"].get<std::string>();
  g.has_tool = j.value("has_tool", false);

  // Scene: every key optional, defaults from Scene.
  if (j.contains("scene")) g.scene = domain::parse_scene(j["scene"], source);
  const Scene& s = g.scene;

  const int d = g.dims();
  struct Part {
    const char* name;
    int first, size;
  };
  std::vector<Part> parts{{"object", kOx, 6}, {"end_effector", kEx, 6}};
  if (g.has_tool) parts.push_back({"tool", kTx, 3});

  g.initial = Eigen::VectorXd::Zero(d);
  if (!j.contains("initial") || !j["initial"].is_object()) fail(source, "initial", "missing or not an object");
  for (const auto& p : parts) {
    if (!j["initial"].contains(p.name)) fail(source, std::string("initial.") + p.name, "missing");
    g.initial.segment(p.first, p.size) = vec(j["initial"][p.name], p.size, source, std::string("initial.") + p.name);
  }

  g.workspace_lo = Eigen::VectorXd::Constant(d, -kPi);
  g.workspace_hi = Eigen::VectorXd::Constant(d, kPi);
  if (!j.contains("workspace") || !j["workspace"].is_object()) fail(source, "workspace", "missing or not an object");
  for (const auto& p : parts) {
    const std::string f = std::string("workspace.") + p.name;
    if (!j["workspace"].contains(p.name)) fail(source, f, "missing");
    const auto& w = j["workspace"][p.name];
    if (!w.is_object() || !w.contains("lo") || !w.contains("hi")) fail(source, f, "expected {\"lo\": [...], \"hi\": [...]}");
    g.workspace_lo.segment(p.first, p.size) = vec(w["lo"], p.size, source, f + ".lo");
    g.workspace_hi.segment(p.first, p.size) = vec(w["hi"], p.size, source, f + ".hi");
  }
  for (int c = 0; c < d; ++c) {
    if (!(g.workspace_lo(c) <= g.workspace_hi(c))) fail(source, "workspace", coord_name(c) + " needs lo <= hi");
    if (g.initial(c) < g.workspace_lo(c) || g.initial(c) > g.workspace_hi(c))
      fail(source, "initial", coord_name(c) + " = " + std::to_string(g.initial(c)) + " is outside the workspace [" +
                                  std::to_string(g.workspace_lo(c)) + ", " + std::to_string(g.workspace_hi(c)) + "]");
  }

  if (j.contains("success_error")) {
    g.success_error = number(j["success_error"], source, "success_error");
    if (!(g.success_error > 0)) fail(source, "success_error", "must be > 0");
  }

  if (!j.contains("operators") || !j["operators"].is_object() || j["operators"].empty())
    fail(source, "operators", "missing or empty");
  for (const auto& [name, o] : j["operators"].items()) {
    const std::string f = "operators." + name;
    if (!o.is_object()) fail(source, f, "expected an object");
    OperatorSpec op;
    op.action = name;
    if (!o.contains("kind") || !o["kind"].is_string()) fail(source, f + ".kind", "missing or not a string");
    op.kind = o["kind"].get<std::string>();
    try {
      op.model = &operator_model(op.kind);
    } catch (const std::invalid_argument& e) {
      fail(source, f + ".kind", e.what());
    }
    if (!o.contains("skill") || !o["skill"].is_string()) fail(source, f + ".skill", "missing or not a string");
    op.skill = o["skill"].get<std::string>();
    const skills::SkillRecord* record = nullptr;
    try {
      record = &skills::skill_record(op.skill);
    } catch (const std::invalid_argument& e) {
      fail(source, f + ".skill", e.what());
    }
    if (record->world_dims != op.model->skill_world_dims()) {
      std::vector<std::string> fit;
      for (const auto& n : skills::skill_names())
        if (skills::skill_record(n).world_dims == op.model->skill_world_dims()) fit.push_back(n);
      fail(source, f + ".skill", "'" + op.skill + "' cannot run kind " + op.kind + " (it maps " + std::to_string(record->world_dims) +
                                     " long-horizon degrees of freedom, the kind " + std::to_string(op.model->skill_world_dims()) +
                                     "); allowed: " + join(fit, ", ", "(none)"));
    }
    const auto& names = op.model->variables();
    if (o.contains("vars")) {
      if (!o["vars"].is_object()) fail(source, f + ".vars", "expected an object");
      for (const auto& [vn, vv] : o["vars"].items()) {
        if (std::find(names.begin(), names.end(), vn) == names.end())
          fail(source, f + ".vars." + vn, "not a variable of this kind; allowed: " + join(names, ", ", "(none)"));
        op.vars[vn] = parse_var(vv, source, f + ".vars." + vn);
      }
    }
    for (const auto& vn : names)
      if (!op.vars.count(vn)) op.vars[vn] = VarSpec{VarSpec::Kind::rule, 0, 0, {}, "keep"};
    if (const auto problem = op.model->check(op)) fail(source, f + problem->field, problem->message);
    for (const auto& [vn, vs] : op.vars) {
      if (vs.kind == VarSpec::Kind::rule && vs.rule == "flush_wall" && (vn != "y" || !s.has_wall))
        fail(source, f + ".vars." + vn, "rule flush_wall applies to y and needs scene.wall_y");
      if (vs.kind == VarSpec::Kind::rule && vs.rule == "edge" && (vn != "x" || !s.has_edge))
        fail(source, f + ".vars." + vn, "rule edge applies to x and needs scene.edge_x");
    }
    if (o.contains("constraints")) {
      if (!o["constraints"].is_array()) fail(source, f + ".constraints", "expected an array of names");
      const auto& known = switch_constraint_names();
      for (const auto& c : o["constraints"]) {
        if (!c.is_string() || std::find(known.begin(), known.end(), c.get<std::string>()) == known.end())
          fail(source, f + ".constraints", "unknown constraint " + dump(c) + "; allowed: " + join(known, ", ", "(none)"));
        const std::string cn = c.get<std::string>();
        if ((cn == "clear_wall" || cn == "flush_wall") && !s.has_wall) fail(source, f + ".constraints", cn + " needs scene.wall_y");
        if (cn == "overhang" && !s.has_edge) fail(source, f + ".constraints", "overhang needs scene.edge_x");
        op.constraints.push_back(cn);
      }
    }
    if (op.model->needs_tool() && !g.has_tool) fail(source, f + ".kind", "tool operators need has_tool = true");
    if (o.contains("ee_after")) {
      op.ee_after = o["ee_after"].get<std::string>();
      if (op.ee_after != "behind" && op.ee_after != "on_top") fail(source, f + ".ee_after", "allowed: behind, on_top");
    }
    if (o.contains("grasp")) {
      op.grasp = o["grasp"].get<std::string>();
      if (op.grasp != "top" && op.grasp != "side") fail(source, f + ".grasp", "allowed: top, side");
    }
    for (const auto& [k, v] : o.items()) {
      static const std::set<std::string> okeys{"kind", "skill", "vars", "constraints", "ee_after", "grasp", "comment"};
      if (!okeys.count(k)) fail(source, f + "." + k, "unknown field; allowed: kind, skill, vars, constraints, ee_after, grasp, comment");
    }
    g.operators[name] = std::move(op);
  }
  return g;
}

DomainGeometry load_geometry(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read geometry file " + path.string());
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path.string() + ": not valid JSON: " + e.what());
  }
  return parse_geometry(j, path.string());
}

}  // namespace lsp::planner
