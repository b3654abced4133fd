#include "common/skills/registry.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <stdexcept>

#include "common/skills/frames.hpp"

namespace lsp::skills {

// records.cpp: the library's records, in library order.
std::vector<SkillRecord> library_records();

namespace {

// Records never move (a deque keeps references valid), so skill_record() may hand out references
// while a test registers another skill.
struct Registry {
  std::mutex mutex;
  std::deque<SkillRecord> records;
  Registry() {
    for (auto& r : library_records()) records.push_back(std::move(r));
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

double regulated_residual(const Eigen::RowVectorXd& state, const std::vector<int>& columns, const std::vector<int>& angles) {
  double r2 = 0.0;
  for (int i : columns) {
    const bool angle = std::find(angles.begin(), angles.end(), i) != angles.end();
    const double v = angle ? wrap_angle(state(i)) : state(i);
    r2 += v * v;
  }
  return std::sqrt(r2);
}

const SkillRecord& skill_record(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const SkillRecord& rec : r.records)
    if (rec.name == name) return rec;
  std::string allowed;
  for (const SkillRecord& rec : r.records) allowed += (allowed.empty() ? "" : ", ") + rec.name;
  throw std::invalid_argument("unknown skill '" + name + "'; allowed: " + allowed);
}

void register_skill(SkillRecord record) {
  if (record.name.empty()) throw std::invalid_argument("register_skill: the record has no name");
  if (!record.make || !record.gamma || !record.phi || !record.residual)
    throw std::invalid_argument("register_skill: skill '" + record.name + "' needs make, gamma, phi and residual");
  if (record.state_dims < 1 || record.world_dims < 1)
    throw std::invalid_argument("register_skill: skill '" + record.name + "' needs state_dims and world_dims >= 1");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const SkillRecord& rec : r.records)
    if (rec.name == record.name) throw std::invalid_argument("register_skill: skill '" + record.name + "' is already registered");
  r.records.push_back(std::move(record));
}

std::unique_ptr<Skill> make_skill(const std::string& name, const nlohmann::json& overrides) { return skill_record(name).make(overrides); }

std::vector<std::string> skill_names() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const SkillRecord& rec : r.records) names.push_back(rec.name);
  return names;
}

}  // namespace lsp::skills
