#include "planner/bench/benchmark_data.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "common/base/angles.hpp"
#include "common/base/numbers.hpp"
#include "common/base/text.hpp"

namespace lsp::planner::bench {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& field, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "': " + field + ": " + what);
}

std::array<double, 2> range_of(const std::filesystem::path& file, const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 2) fail(file, field, "expected [lo, hi], got " + j.dump());
  std::array<double, 2> r{};
  try {
    for (int i = 0; i < 2; ++i) r[static_cast<std::size_t>(i)] = parse_number_json(j[static_cast<std::size_t>(i)], field);
  } catch (const std::invalid_argument& e) {
    fail(file, field, e.what());
  }
  if (!(r[0] <= r[1])) fail(file, field, "expected lo <= hi, got " + j.dump());
  return r;
}

TargetRanges targets_of(const std::filesystem::path& file, const nlohmann::json& j) {
  const std::string at = "random_targets";
  if (!j.is_object()) fail(file, at, "expected an object");
  static const std::vector<std::string> keys{"comment", "x_m", "y_m", "z_m", "yaw_rad", "flip"};
  for (const auto& [k, v] : j.items())
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) fail(file, at, unknown_message("field", k, keys));
  for (const char* k : {"x_m", "y_m", "z_m", "yaw_rad", "flip"})
    if (!j.contains(k)) fail(file, at + "." + k, "missing");
  TargetRanges t;
  t.x_m = range_of(file, j["x_m"], at + ".x_m");
  t.y_m = range_of(file, j["y_m"], at + ".y_m");
  t.yaw_rad = range_of(file, j["yaw_rad"], at + ".yaw_rad");
  if (j["z_m"] != "resting") t.z_m = range_of(file, j["z_m"], at + ".z_m");
  static const std::vector<std::string> flips{"always", "never", "variant"};
  const std::string flip = j["flip"].is_string() ? j["flip"].get<std::string>() : j["flip"].dump();
  if (flip == "always") t.flip = TargetRanges::Flip::always;
  else if (flip == "never") t.flip = TargetRanges::Flip::never;
  else if (flip == "variant") t.flip = TargetRanges::Flip::variant;
  else fail(file, at + ".flip", unknown_message("flip", flip, flips));
  return t;
}

}  // namespace

BenchmarkData load_benchmarks(const std::filesystem::path& domain_dir) {
  const std::filesystem::path file = domain_dir / "benchmarks.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read '" + file.string() + "' (the domain's benchmark data)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) fail(file, "(top)", "expected a JSON object");
  static const std::vector<std::string> keys{"comment", "optimizers_skeleton", "random_targets"};
  for (const auto& [k, v] : j.items())
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) fail(file, "(top)", unknown_message("field", k, keys));
  BenchmarkData d;
  if (!j.contains("optimizers_skeleton") || !j["optimizers_skeleton"].is_array())
    fail(file, "optimizers_skeleton", "expected an array of action names");
  for (const auto& a : j["optimizers_skeleton"]) {
    if (!a.is_string()) fail(file, "optimizers_skeleton", "expected action names, got " + a.dump());
    d.optimizers_skeleton.push_back(a.get<std::string>());
  }
  if (!j.contains("random_targets")) fail(file, "random_targets", "missing");
  d.targets = targets_of(file, j["random_targets"]);
  return d;
}

planner::Target random_target(const TargetRanges& t, const planner::DomainGeometry& g, std::mt19937_64& rng, bool flipped) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double r[5];
  for (double& v : r) v = u(rng);
  auto in = [](double z, const std::array<double, 2>& range) { return range[0] + (range[1] - range[0]) * z; };
  planner::Target target;
  target.value = g.initial;
  target.scored = {kOx, kOy, kOz, kOroll, kOpitch, kOyaw};
  Eigen::VectorXd& v = target.value;
  // Which face ends up down after a flip: roll or pitch by +-pi/2.
  const int rep = std::min(3, static_cast<int>(4 * r[4]));
  const bool flip = t.flip == TargetRanges::Flip::always || (t.flip == TargetRanges::Flip::variant && flipped);
  v(kOx) = in(r[0], t.x_m), v(kOy) = in(r[1], t.y_m), v(kOyaw) = in(r[3], t.yaw_rad);
  v(kOroll) = flip && rep == 0 ? kPi / 2 : flip && rep == 2 ? -kPi / 2 : 0.0;
  v(kOpitch) = flip && rep == 1 ? -kPi / 2 : flip && rep == 3 ? kPi / 2 : 0.0;
  if (t.z_m) {
    v(kOz) = in(r[2], *t.z_m);
  } else {
    // Resting on a face: a roll stands the box's y extent up, a pitch its x extent.
    const double up = !flip ? g.scene.object_size.z() : rep % 2 == 0 ? g.scene.object_size.y() : g.scene.object_size.x();
    v(kOz) = g.scene.table_z + 0.5 * up;
  }
  return target;
}

}  // namespace lsp::planner::bench
