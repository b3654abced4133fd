#include "planner/client/plan_args.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/base/numbers.hpp"

namespace lsp::planner {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

}  // namespace

nlohmann::json parse_pose(const std::string& text, int count, const std::string& flag, const std::string& form,
                          bool allow_unscored) {
  const std::string expected = flag + ": expected " + std::to_string(count) + " comma-separated numbers " + form +
                               " (m, rad; angles may be written pi/2" + (allow_unscored ? "; _ = not scored" : "") + "), got '" +
                               text + "'";
  nlohmann::json out = nlohmann::json::array();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (allow_unscored && item == "_") {
      out.push_back(nullptr);
    } else {
      try {
        out.push_back(parse_number_text(item));
      } catch (const std::invalid_argument&) {
        throw std::invalid_argument(expected);
      }
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(out.size()) != count) throw std::invalid_argument(expected);
  if (allow_unscored && std::all_of(out.begin(), out.end(), [](const nlohmann::json& v) { return v.is_null(); }))
    throw std::invalid_argument(flag + ": scores nothing; give at least one number, got '" + text + "'");
  return out;
}

nlohmann::json plan_request(const PlanArgs& a) {
  if (a.domain.empty()) throw std::invalid_argument("--domain: required, a domain name such as npm, ppm or pm");
  if (a.target.empty() && a.target_tool.empty())
    throw std::invalid_argument("--target: required, the object pose x,y,z,roll,pitch,yaw (m, rad)");
  nlohmann::json r{{"domain", a.domain}};
  nlohmann::json target = nlohmann::json::object();
  if (!a.target.empty()) target["object"] = parse_pose(a.target, 6, "--target", "x,y,z,roll,pitch,yaw", true);
  if (!a.target_tool.empty()) target["tool"] = parse_pose(a.target_tool, 3, "--target-tool", "x,y,yaw", true);
  r["target"] = target;
  nlohmann::json initial = nlohmann::json::object();
  if (!a.initial.empty()) initial["object"] = parse_pose(a.initial, 6, "--initial", "x,y,z,roll,pitch,yaw", false);
  if (!a.initial_ee.empty()) initial["end_effector"] = parse_pose(a.initial_ee, 6, "--initial-ee", "x,y,z,roll,pitch,yaw", false);
  if (!a.initial_tool.empty()) initial["tool"] = parse_pose(a.initial_tool, 3, "--initial-tool", "x,y,yaw", false);
  if (!initial.empty()) r["initial"] = initial;
  if (a.solutions) {
    if (*a.solutions < 1 || *a.solutions > 100)
      throw std::invalid_argument("--solutions: expected an integer in [1, 100], got " + std::to_string(*a.solutions));
    r["solutions"] = *a.solutions;
  }
  if (a.max_iterations) {
    if (*a.max_iterations < 1 || *a.max_iterations > 1000000)
      throw std::invalid_argument("--max-iterations: expected an integer in [1, 1000000], got " + std::to_string(*a.max_iterations));
    r["max_iterations"] = *a.max_iterations;
  }
  if (a.seed) {
    if (*a.seed < 0) throw std::invalid_argument("--seed: expected an integer >= 0, got " + std::to_string(*a.seed));
    r["seed"] = *a.seed;
  }
  if (!a.optimizer.empty()) {
    if (a.optimizer != "cem-md" && a.optimizer != "shooting" && a.optimizer != "ttgo")
      throw std::invalid_argument("--optimizer: expected cem-md, shooting or ttgo, got '" + a.optimizer + "'");
    r["optimizer"] = a.optimizer;
  }
  if (a.deadline_ms) {
    if (!(*a.deadline_ms > 0 && *a.deadline_ms <= 3'600'000))
      throw std::invalid_argument("--deadline-ms: expected a number in (0, 3600000], got " + std::to_string(*a.deadline_ms));
    r["deadline_ms"] = *a.deadline_ms;
  }
  if (a.verify) r["verify"] = true;
  if (a.no_converge) r["converge"] = false;
  if (a.explain) r["explain"] = true;
  return r;
}

nlohmann::json initial_configuration(const nlohmann::json& geometry, const nlohmann::json& request) {
  nlohmann::json out = nlohmann::json::object();
  const auto read = [&](const nlohmann::json& parts, const std::string& where) {
    if (!parts.is_object()) return;
    for (const auto& [name, values] : parts.items()) {
      if (!values.is_array()) throw std::invalid_argument(where + "." + name + ": expected an array of numbers");
      nlohmann::json numbers = nlohmann::json::array();
      for (std::size_t i = 0; i < values.size(); ++i)
        numbers.push_back(parse_number_json(values[i], where + "." + name + "[" + std::to_string(i) + "]"));
      out[name] = numbers;
    }
  };
  if (geometry.is_object() && geometry.contains("initial")) read(geometry["initial"], "geometry.initial");
  if (request.is_object() && request.contains("initial")) read(request["initial"], "initial");
  return out;
}

std::string skill_of(const nlohmann::json& geometry, const std::string& action) {
  if (!geometry.is_object() || !geometry.contains("operators") || !geometry["operators"].is_object()) return "?";
  const auto& ops = geometry["operators"];
  if (!ops.contains(action) || !ops[action].is_object()) return "?";
  const auto& skill = ops[action].value("skill", nlohmann::json());
  return skill.is_string() ? skill.get<std::string>() : "?";
}

}  // namespace lsp::planner
