#include "planner/core/operators/operator_model.hpp"

#include <map>
#include <stdexcept>

#include "common/base/text.hpp"

namespace lsp::planner {

// One factory per kind, each in the kind's own file.
std::unique_ptr<OperatorModel> make_planar_model();
std::unique_ptr<OperatorModel> make_pivot_model();
std::unique_ptr<OperatorModel> make_grasp_carry_model();
std::unique_ptr<OperatorModel> make_tool_grasp_model();
std::unique_ptr<OperatorModel> make_tool_place_model();
std::unique_ptr<OperatorModel> make_tool_pull_model();
std::unique_ptr<OperatorModel> make_tool_release_model();

namespace {

const std::vector<std::unique_ptr<OperatorModel>>& models() {
  static const std::vector<std::unique_ptr<OperatorModel>> m = [] {
    std::vector<std::unique_ptr<OperatorModel>> v;
    v.push_back(make_planar_model());
    v.push_back(make_pivot_model());
    v.push_back(make_grasp_carry_model());
    v.push_back(make_tool_grasp_model());
    v.push_back(make_tool_place_model());
    v.push_back(make_tool_pull_model());
    v.push_back(make_tool_release_model());
    return v;
  }();
  return m;
}

}  // namespace

std::optional<OperatorModel::Problem> OperatorModel::check(const OperatorSpec&) const { return std::nullopt; }

const OperatorModel& operator_model(const std::string& kind) {
  for (const auto& m : models())
    if (m->kind() == kind) return *m;
  throw std::invalid_argument("unknown kind '" + kind + "'; allowed: " + join(operator_kinds()));
}

std::vector<std::string> operator_kinds() {
  std::vector<std::string> k;
  for (const auto& m : models()) k.push_back(m->kind());
  return k;
}

const std::vector<std::string>& switch_constraint_names() {
  static const std::vector<std::string> names{"on_table", "clear_wall", "flush_wall", "overhang", "reach", "tool_on_table"};
  return names;
}

SwitchFlag switch_flag(const std::string& name) {
  static const std::map<std::string, SwitchFlag> flags{{"on_table", kOnTable}, {"clear_wall", kClearWall}, {"flush_wall", kFlushWall},
                                                       {"overhang", kOverhang}, {"reach", kReach},       {"tool_on_table", kToolOnTable}};
  const auto it = flags.find(name);
  if (it == flags.end()) throw std::invalid_argument("unknown constraint '" + name + "'; allowed: " + join(switch_constraint_names()));
  return it->second;
}

}  // namespace lsp::planner
