#include "common/skills/parameters.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lsp::skills {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string interval(const Param& p) {
  std::string lo = p.min <= -1e300 ? "-inf" : fmt(p.min);
  std::string hi = p.max >= 1e300 ? "inf" : fmt(p.max);
  return std::string(p.min_open ? "(" : "[") + lo + ", " + hi + (p.max_open ? ")" : "]");
}

// Bounds written by to_json() come back bit-identical (nlohmann keeps doubles exactly), so equality
// up to a few ulps is the right test for "the caller left a fixed bound as it is".
bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); }

double number(const nlohmann::json& v, const std::string& what, const std::string& skill) {
  if (!v.is_number()) throw std::invalid_argument(skill + ": " + what + " must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw std::invalid_argument(skill + ": " + what + " must be finite");
  return x;
}

}  // namespace

void ParamSet::fail(const std::string& field, const std::string& what) const {
  throw std::invalid_argument(skill_ + ": " + field + " " + what);
}

void ParamSet::add(Param p) {
  for (const auto& q : params_)
    if (q.key == p.key) throw std::logic_error(skill_ + ": parameter '" + p.key + "' registered twice");
  params_.push_back(std::move(p));
}

double ParamSet::get(const std::string& key) const {
  for (const auto& p : params_)
    if (p.key == key) return p.value;
  throw std::logic_error(skill_ + ": no parameter '" + key + "'");
}

AxisSpec& ParamSet::state_axis(const std::string& name) {
  for (auto& a : state_)
    if (a.name == name) return a;
  throw std::logic_error(skill_ + ": no state axis '" + name + "'");
}

AxisSpec& ParamSet::action_axis(const std::string& name) {
  for (auto& a : action_)
    if (a.name == name) return a;
  throw std::logic_error(skill_ + ": no action axis '" + name + "'");
}

void ParamSet::apply_scalars(const nlohmann::json& o) {
  if (o.is_null()) return;
  if (!o.is_object()) throw std::invalid_argument(skill_ + ": overrides must be a JSON object, got " + o.dump());
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string& key = it.key();
    if (key == "state_grid" || key == "action_grid") continue;
    if (key == "skill") {
      if (!it->is_string() || it->get<std::string>() != skill_)
        fail("field 'skill'", "= " + it->dump() + " does not match; expected \"" + skill_ + "\"");
      continue;
    }
    Param* p = nullptr;
    for (auto& q : params_)
      if (q.key == key) p = &q;
    if (p == nullptr) {
      std::string allowed = "skill, state_grid, action_grid";
      for (const auto& q : params_) allowed += ", " + q.key;
      fail("unknown field '" + key + "';", "allowed: " + allowed);
    }
    const nlohmann::json* v = &*it;
    if (it->is_object()) {
      for (auto jt = it->begin(); jt != it->end(); ++jt) {
        if (jt.key() == "value") continue;
        if (jt.key() == "unit") {
          if (*jt != p->unit) fail("field '" + key + ".unit'", "= " + jt->dump() + " differs from the model's unit \"" + p->unit + "\"");
        } else if (jt.key() != "source") {
          fail("field '" + key + "." + jt.key() + "'", "is unknown; allowed: value, unit, source");
        }
      }
      if (!it->contains("value")) fail("field '" + key + "'", "is an object without 'value'");
      v = &(*it)["value"];
    }
    const double x = number(*v, "field '" + key + "'", skill_);
    const bool lo_ok = p->min_open ? x > p->min : x >= p->min;
    const bool hi_ok = p->max_open ? x < p->max : x <= p->max;
    if (!lo_ok || !hi_ok)
      fail("field '" + key + "'", "= " + fmt(x) + " is out of range; allowed " + interval(*p) + (p->unit.empty() ? "" : " " + p->unit));
    if (p->integer && x != std::floor(x)) fail("field '" + key + "'", "= " + fmt(x) + " must be a whole number");
    p->value = x;
  }
}

void ParamSet::apply_axes(const nlohmann::json& o) {
  if (o.is_null()) return;
  if (o.contains("state_grid")) apply_axis_group(o["state_grid"], state_, "state_grid");
  if (o.contains("action_grid")) apply_axis_group(o["action_grid"], action_, "action_grid");
  // Re-validate every axis: a derived bound may have moved past an unchanged one.
  for (const auto* group : {&state_, &action_})
    for (const auto& a : *group)
      if (!a.categorical && !(a.lo < a.hi))
        fail("axis '" + a.name + "'", "has lo = " + fmt(a.lo) + " >= hi = " + fmt(a.hi) + "; need lo < hi");
}

void ParamSet::apply_axis_group(const nlohmann::json& g, std::vector<AxisSpec>& axes, const std::string& field) {
  auto find = [&](const std::string& name) -> AxisSpec& {
    for (auto& a : axes)
      if (a.name == name) return a;
    std::string allowed;
    for (const auto& a : axes) allowed += (allowed.empty() ? "" : ", ") + a.name;
    fail(field + ": unknown axis '" + name + "';", "allowed: " + allowed);
  };
  if (g.is_object()) {
    for (auto it = g.begin(); it != g.end(); ++it) {
      if (!it->is_object()) fail(field + "." + it.key(), "must be an object such as {\"nodes\": 21}, got " + it->dump());
      apply_axis(*it, find(it.key()), field + "." + it.key());
    }
  } else if (g.is_array()) {
    for (const auto& e : g) {
      if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
        fail(field, "entries must be objects with a string 'name', got " + e.dump());
      const std::string name = e["name"].get<std::string>();
      apply_axis(e, find(name), field + "." + name);
    }
  } else {
    fail(field, "must be an array of axes or an object keyed by axis name, got " + g.dump());
  }
}

void ParamSet::apply_axis(const nlohmann::json& o, AxisSpec& a, const std::string& field) {
  double lo = a.lo, hi = a.hi;
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string& k = it.key();
    const std::string f = field + "." + k;
    if (k == "name" || k == "source") continue;
    if (k == "unit") {
      if (*it != a.unit) fail(f, "= " + it->dump() + " differs from the model's unit \"" + a.unit + "\"");
    } else if (k == "kind") {
      const char* kind = a.categorical ? "categorical" : "continuous";
      if (*it != kind) fail(f, "= " + it->dump() + " cannot change; the axis is " + kind);
    } else if (k == "values") {
      if (!a.categorical) fail(f, "is only for categorical axes");
      bool numbers = it->is_array();
      if (numbers)
        for (const auto& v : *it) numbers = numbers && v.is_number();
      if (!numbers || it->get<std::vector<double>>() != a.values)
        fail(f, "= " + it->dump() + " cannot change; the model's values are " + nlohmann::json(a.values).dump());
    } else if (k == "nodes") {
      if (a.categorical) fail(f, "does not apply to a categorical axis");
      const double n = number(*it, f, skill_);
      if (n != std::floor(n) || n < 2 || n > 100000) fail(f, "= " + fmt(n) + " is out of range; allowed a whole number in [2, 100000]");
      a.nodes = static_cast<int>(n);
    } else if (k == "grading") {
      if (a.categorical) fail(f, "does not apply to a categorical axis");
      const double g = number(*it, f, skill_);
      if (!(g >= 0.0 && g <= 20.0)) fail(f, "= " + fmt(g) + " is out of range; allowed [0, 20] (0 = uniform nodes)");
      a.grading = g;
    } else if (k == "lo" || k == "hi") {
      if (a.categorical) fail(f, "does not apply to a categorical axis");
      const double x = number(*it, f, skill_);
      const double cur = k == "lo" ? a.lo : a.hi;
      if (a.bounds_fixed) {
        if (!same(x, cur)) fail(f, "= " + fmt(x) + " cannot change; the bound follows from the model and is " + fmt(cur));
      } else if (k == "lo" && x < a.min_lo) {
        fail(f, "= " + fmt(x) + " is out of range; allowed >= " + fmt(a.min_lo) + " " + a.unit);
      } else if (k == "hi" && x > a.max_hi) {
        fail(f, "= " + fmt(x) + " is out of range; allowed <= " + fmt(a.max_hi) + " " + a.unit);
      }
      (k == "lo" ? lo : hi) = a.bounds_fixed ? cur : x;
    } else {
      fail(f, "is unknown; allowed: name, kind, unit, source, lo, hi, nodes, grading, values");
    }
  }
  if (!a.categorical && !(lo < hi)) fail(field, "has lo = " + fmt(lo) + " >= hi = " + fmt(hi) + "; need lo < hi");
  a.lo = lo;
  a.hi = hi;
}

tt::Grid ParamSet::build(const std::vector<AxisSpec>& axes) {
  std::vector<tt::Axis> out;
  out.reserve(axes.size());
  for (const auto& a : axes)
    out.push_back(a.categorical ? tt::Axis::categorical(a.name, a.values) : tt::Axis::graded(a.name, a.lo, a.hi, a.nodes, a.grading));
  return tt::Grid(std::move(out));
}

nlohmann::json ParamSet::to_json() const {
  nlohmann::json j;
  j["skill"] = skill_;
  for (const auto& p : params_) j[p.key] = {{"value", p.value}, {"unit", p.unit}, {"source", p.source}};
  auto axes = [](const std::vector<AxisSpec>& g) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& a : g) {
      nlohmann::json e = {{"name", a.name}, {"unit", a.unit}, {"source", a.source}};
      if (a.categorical) {
        e["kind"] = "categorical";
        e["values"] = a.values;
      } else {
        e["kind"] = "continuous";
        e["lo"] = a.lo;
        e["hi"] = a.hi;
        e["nodes"] = a.nodes;
        if (a.grading > 0.0) e["grading"] = a.grading;
      }
      arr.push_back(std::move(e));
    }
    return arr;
  };
  j["state_grid"] = axes(state_);
  j["action_grid"] = axes(action_);
  return j;
}

}  // namespace lsp::skills
