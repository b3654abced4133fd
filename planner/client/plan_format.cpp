#include "planner/client/plan_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>

#include "common/base/angles.hpp"
#include "planner/client/plan_args.hpp"
#include "planner/client/plan_explanation.hpp"

namespace lsp::planner {

namespace {


std::string printf_text(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}


// Degrees in (-180, 180], one decimal.
std::string degrees(double rad) {
  double d = std::remainder(rad * 180.0 / kPi, 360.0);
  if (d <= -180.0 + 0.05) d += 360.0;
  return fixed_text(d, 1);
}

std::string short_number(double v) { return std::abs(v) < 1e-12 ? "0" : printf_text("%.3g", v); }

const nlohmann::json& member(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw std::invalid_argument(where + ": missing '" + key + "'");
  return j[key];
}

double number(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const auto& v = member(j, key, where);
  if (!v.is_number()) throw std::invalid_argument(where + "." + key + ": expected a number, got " + v.dump());
  return v.get<double>();
}

const nlohmann::json& array(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const auto& v = member(j, key, where);
  if (!v.is_array()) throw std::invalid_argument(where + "." + key + ": expected an array, got " + v.dump());
  return v;
}

// Pose cells of `values` (positions m, angles deg); `angle` flags the angular entries; null -> "_".
std::vector<std::string> pose_cells(const nlohmann::json& values, const std::vector<bool>& angle, const std::string& where) {
  std::vector<std::string> cells;
  for (std::size_t i = 0; i < angle.size(); ++i) {
    if (!values.is_array() || i >= values.size()) {
      cells.push_back("?");
      continue;
    }
    const auto& v = values[i];
    if (v.is_null()) {
      cells.push_back("_");
    } else if (v.is_number()) {
      cells.push_back(angle[i] ? degrees(v.get<double>()) : fixed_text(v.get<double>(), 3));
    } else {
      throw std::invalid_argument(where + "[" + std::to_string(i) + "]: expected a number, got " + v.dump());
    }
  }
  return cells;
}

const std::vector<bool> kObjectAngles{false, false, false, true, true, true};
const std::vector<bool> kToolAngles{false, false, true};

bool domain_has_tool(const nlohmann::json& geometry, const nlohmann::json& solutions) {
  if (geometry.is_object() && geometry.value("has_tool", false)) return true;
  for (const auto& s : solutions)
    if (s.is_object() && s.contains("subgoals") && s["subgoals"].is_array())
      for (const auto& g : s["subgoals"])
        if (g.is_object() && g.contains("tool")) return true;
  return false;
}

std::string verified_text(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  return "- (not checked)";
}

}  // namespace

std::string fixed_text(double v, int digits) {
  const double unit = std::pow(10.0, -digits);
  if (std::abs(v) < 0.5 * unit) v = 0.0;
  char format[16];
  std::snprintf(format, sizeof format, "%%.%df", digits);
  return printf_text(format, v);
}

void print_aligned(std::ostream& out, const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                   const std::vector<bool>& right, const std::string& indent) {
  std::size_t columns = header.size();
  for (const auto& row : rows) columns = std::max(columns, row.size());
  std::vector<std::size_t> width(columns, 0);
  const auto widen = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) width[c] = std::max(width[c], cells[c].size());
  };
  widen(header);
  for (const auto& row : rows) widen(row);
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string text = indent;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      const bool r = c < right.size() && right[c];
      const bool last = c + 1 == cells.size();
      text += r ? pad + cells[c] : cells[c] + (last ? "" : pad);
      if (!last) text += "  ";
    }
    out << text << "\n";
  };
  if (!header.empty()) line(header);
  for (const auto& row : rows) line(row);
}

void print_plan(std::ostream& out, const nlohmann::json& request, const nlohmann::json& result, const nlohmann::json& geometry) {
  const auto& solutions = array(result, "solutions", "result");
  const std::string domain = request.value("domain", std::string("?"));
  const nlohmann::json stats = result.value("stats", nlohmann::json::object());
  out << domain << ": " << solutions.size() << (solutions.size() == 1 ? " solution" : " solutions");
  if (stats.contains("elapsed_ms") && stats["elapsed_ms"].is_number())
    out << " in " << fixed_text(stats["elapsed_ms"].get<double>(), 1) << " ms";
  if (stats.is_object() && !stats.empty()) {
    out << " (" << stats.value("status", std::string("?"));
    if (stats.contains("first_solution_ms") && stats["first_solution_ms"].is_number())
      out << "; first after " << fixed_text(stats["first_solution_ms"].get<double>(), 1) << " ms";
    out << "; " << stats.value("iterations", 0) << " iterations, " << stats.value("optimizer_calls", 0)
        << " optimiser runs, " << stats.value("screened", 0) << " skeletons screened out)";
  }
  out << "\n";

  const bool tool = domain_has_tool(geometry, solutions);
  const nlohmann::json initial = initial_configuration(geometry, request);
  const nlohmann::json target = request.value("target", nlohmann::json::object());

  std::vector<std::string> header{"step", "action", "skill", "x [m]", "y [m]", "z [m]", "roll [deg]", "pitch [deg]", "yaw [deg]"};
  if (tool) header.insert(header.end(), {"tool x [m]", "tool y [m]", "tool yaw [deg]"});
  header.push_back("value V_k");
  std::vector<bool> right(header.size(), true);
  right[1] = right[2] = false;

  // A row: step label, action, skill, the object (and tool) pose, value.
  const auto row = [&](const std::string& step, const std::string& action, const std::string& skill, const nlohmann::json& config,
                       const std::string& value, const std::string& where) {
    std::vector<std::string> cells{step, action, skill};
    const auto part = [&](const char* name, const std::vector<bool>& angles) {
      const nlohmann::json values = config.is_object() && config.contains(name) ? config[name] : nlohmann::json();
      for (auto& c : pose_cells(values, angles, where + "." + name)) cells.push_back(values.is_null() ? "_" : c);
    };
    part("object", kObjectAngles);
    if (tool) part("tool", kToolAngles);
    cells.push_back(value);
    return cells;
  };

  for (std::size_t k = 0; k < solutions.size(); ++k) {
    const std::string where = "result.solutions[" + std::to_string(k) + "]";
    const auto& s = solutions[k];
    const auto& skeleton = array(s, "skeleton", where);
    const auto& subgoals = array(s, "subgoals", where);
    const auto& values = array(s, "values", where);
    const nlohmann::json actions = s.contains("actions") && s["actions"].is_array() ? s["actions"] : skeleton;
    std::string chain;
    for (const auto& a : skeleton) chain += (chain.empty() ? "" : " -> ") + (a.is_string() ? a.get<std::string>() : a.dump());
    out << "\nsolution " << (k + 1) << ": " << chain << "\n";
    out << "  objective " << fixed_text(number(s, "objective", where), 4) << "   final error " << short_number(number(s, "final_error", where))
        << " (m and rad, over the scored target entries)";
    if (s.contains("violation") && s["violation"].is_number()) out << "   violation " << short_number(s["violation"].get<double>());
    out << "   verified " << verified_text(s.value("verified", nlohmann::json())) << "\n";

    std::vector<std::vector<std::string>> rows;
    rows.push_back(row("0", "start", "-", initial, "-", "initial"));
    for (std::size_t i = 0; i < subgoals.size(); ++i) {
      const std::string action = i < actions.size() && actions[i].is_string() ? actions[i].get<std::string>() : "?";
      const std::string value = i < values.size() && values[i].is_number() ? fixed_text(values[i].get<double>(), 4) : "-";
      rows.push_back(row(std::to_string(i + 1), action, skill_of(geometry, action), subgoals[i], value,
                         where + ".subgoals[" + std::to_string(i) + "]"));
    }
    rows.push_back(row("T", "target", "-", target, "-", "target"));
    print_aligned(out, header, rows, right, "  ");
  }
  if (solutions.empty()) out << "no solution reached the target\n";
  print_explanation(out, result);
}

void print_progress(std::ostream& out, const nlohmann::json& report) {
  const auto num = [&](const nlohmann::json& j, const char* key, auto format) -> std::string {
    return j.is_object() && j.contains(key) && j[key].is_number() ? format(j[key].get<double>()) : "?";
  };
  const nlohmann::json s = report.value("solution", nlohmann::json::object());
  std::string chain;
  if (s.is_object() && s.contains("skeleton") && s["skeleton"].is_array())
    for (const auto& a : s["skeleton"]) chain += (chain.empty() ? "" : " -> ") + (a.is_string() ? a.get<std::string>() : a.dump());
  const std::string event = report.value("event", std::string("?"));
  out << "progress " << num(report, "elapsed_ms", [](double v) { return fixed_text(v, 1); }) << " ms  "
      << (event == "solution" ? "new solution" : event == "improved" ? "improved    " : event) << "  "
      << (chain.empty() ? std::string("?") : chain) << "  objective " << num(s, "objective", [](double v) { return fixed_text(v, 4); })
      << "  final error " << num(s, "final_error", short_number) << "\n";
}

void print_verification(std::ostream& out, const std::string& label, const nlohmann::json& result) {
  const auto& steps = array(result, "steps", "result");
  const auto& verified = member(result, "verified", "result");
  out << label << ": verified " << verified_text(verified) << "   executed final error "
      << short_number(number(result, "final_error", "result")) << " (m and rad)";
  if (result.contains("planned_final_error") && result["planned_final_error"].is_number())
    out << "   planned " << short_number(result["planned_final_error"].get<double>());
  out << "\n";
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string where = "result.steps[" + std::to_string(i) + "]";
    const auto& st = steps[i];
    const auto& success = member(st, "success", where);
    rows.push_back({std::to_string(i + 1), st.value("action", std::string("?")), st.value("skill", std::string("?")),
                    success.is_boolean() ? (success.get<bool>() ? "yes" : "no") : "?", fixed_text(number(st, "residual", where), 4)});
  }
  print_aligned(out, {"step", "action", "skill", "success", "residual (m and rad)"}, rows, {true, false, false, false, true}, "  ");
}

}  // namespace lsp::planner
