#pragma once
// ParamSet: a skill's documented settings (physical constants with unit and source, grid axes with
// bounds and node counts), overridable from JSON with range checks, and written back as JSON so that
// the skill can be rebuilt from its model file.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/tt/grid.hpp"

namespace lsp::skills {

/// One scalar setting and the interval it may take.
struct Param {
  std::string key;
  double value = 0.0;
  std::string unit;
  std::string source;
  double min = 0.0;          ///< lower end of the allowed interval
  double max = 0.0;          ///< upper end of the allowed interval
  bool min_open = false;     ///< true: value must be > min, false: >= min
  bool max_open = false;     ///< true: value must be < max, false: <= max
  bool integer = false;      ///< value must be a whole number
};

/// One grid axis of a skill: continuous [lo, hi] with `nodes` nodes, or categorical `values`.
struct AxisSpec {
  std::string name;
  std::string unit;
  std::string source;
  bool categorical = false;
  double lo = 0.0;
  double hi = 1.0;
  int nodes = 2;
  /// Grading g of the continuous nodes (tt::Axis::graded): 0 uniform, g > 0 denser towards the middle.
  double grading = 0.0;
  std::vector<double> values;     ///< categorical values (fixed by the model, not overridable)
  bool bounds_fixed = false;      ///< lo/hi follow from the model (periodic angle, slider size...)
  double min_lo = -1e300;         ///< an overridden lo must be >= min_lo
  double max_hi = 1e300;          ///< an overridden hi must be <= max_hi

  /// A continuous axis; `fixed`: bounds follow from the model; an overridden lo/hi must stay in [min_lo, max_hi].
  static AxisSpec continuous(std::string name, std::string unit, std::string source, double lo, double hi, int nodes,
                             bool fixed = false, double min_lo = -1e300, double max_hi = 1e300) {
    AxisSpec a;
    a.name = std::move(name);
    a.unit = std::move(unit);
    a.source = std::move(source);
    a.lo = lo;
    a.hi = hi;
    a.nodes = nodes;
    a.bounds_fixed = fixed;
    a.min_lo = min_lo;
    a.max_hi = max_hi;
    return a;
  }
  static AxisSpec categorical_axis(std::string name, std::string unit, std::string source, std::vector<double> values) {
    AxisSpec a;
    a.name = std::move(name);
    a.unit = std::move(unit);
    a.source = std::move(source);
    a.categorical = true;
    a.values = std::move(values);
    a.bounds_fixed = true;
    return a;
  }
};

class ParamSet {
 public:
  explicit ParamSet(std::string skill) : skill_(std::move(skill)) {}

  /// Registers a setting; the default must itself lie in the allowed interval.
  void add(Param p);
  /// Registers a continuous setting allowed in [min, max] (open ends where min_open / max_open).
  void add(std::string key, double value, std::string unit, std::string source, double min, double max, bool min_open, bool max_open) {
    Param p;
    p.key = std::move(key);
    p.value = value;
    p.unit = std::move(unit);
    p.source = std::move(source);
    p.min = min;
    p.max = max;
    p.min_open = min_open;
    p.max_open = max_open;
    add(std::move(p));
  }
  double get(const std::string& key) const;
  int get_int(const std::string& key) const { return static_cast<int>(get(key)); }

  void add_state_axis(AxisSpec a) { state_.push_back(std::move(a)); }
  void add_action_axis(AxisSpec a) { action_.push_back(std::move(a)); }
  /// Mutable access to an axis, for a skill to set bounds that follow from its parameters.
  AxisSpec& state_axis(const std::string& name);
  AxisSpec& action_axis(const std::string& name);

  /// Applies overrides in the format of to_json() (any subset; a setting may be given as a bare number
  /// or as {"value": x}; axes as an array of {"name", ...} or an object keyed by axis name).
  /// Scalar settings are applied by `apply_scalars`, axes by `apply_axes`, so that a skill can derive
  /// fixed bounds from the new scalars in between. Throws std::invalid_argument naming the skill, the
  /// field, the bad value and the allowed range.
  void apply_scalars(const nlohmann::json& overrides);
  void apply_axes(const nlohmann::json& overrides);

  tt::Grid state_grid() const { return build(state_); }
  tt::Grid action_grid() const { return build(action_); }

  nlohmann::json to_json() const;

 private:
  static tt::Grid build(const std::vector<AxisSpec>& axes);
  void apply_axis_group(const nlohmann::json& group, std::vector<AxisSpec>& axes, const std::string& field);
  void apply_axis(const nlohmann::json& o, AxisSpec& a, const std::string& field);
  [[noreturn]] void fail(const std::string& field, const std::string& what) const;

  std::string skill_;
  std::vector<Param> params_;
  std::vector<AxisSpec> state_;
  std::vector<AxisSpec> action_;
};

}  // namespace lsp::skills
