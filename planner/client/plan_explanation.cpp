#include "planner/client/plan_explanation.hpp"

#include <cstdio>
#include <ostream>
#include <string>

namespace lsp::planner {
namespace {

std::string text(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

std::string chain(const nlohmann::json& names) {
  std::string s;
  if (names.is_array())
    for (const auto& n : names) s += (s.empty() ? "" : " -> ") + (n.is_string() ? n.get<std::string>() : n.dump());
  return s;
}

std::string pose(const nlohmann::json& p) {
  std::string s;
  if (p.is_array())
    for (const auto& v : p) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3f", v.is_number() ? v.get<double>() : 0.0);
      s += (s.empty() ? "" : ", ") + std::string(buf);
    }
  return "(" + s + ")";
}

}  // namespace

void print_explanation(std::ostream& out, const nlohmann::json& result) {
  if (!result.is_object()) return;
  const nlohmann::json start = result.value("symbolic_init", nlohmann::json());
  if (text(start, "source") == "geometry") {
    out << "\nsymbolic start derived from the poses:\n";
    for (const auto& f : start.value("facts", nlohmann::json::array()))
      out << "  " << (f.value("holds", false) ? "    " : "not ") << text(f, "atom") << ": " << text(f, "reason") << "\n";
  }
  const nlohmann::json e = result.value("explanation", nlohmann::json());
  if (!e.is_object()) return;
  out << "\nwhy: " << text(e, "summary") << "\n";
  for (const auto& f : e.value("families", nlohmann::json::array()))
    out << "  " << text(f, "outcome") << "  " << chain(f.value("skeleton", nlohmann::json::array())) << ": " << text(f, "reason") << "\n";
  const nlohmann::json nearest = e.value("nearest", nlohmann::json());
  if (nearest.is_object() && nearest.contains("object"))
    out << "  nearest configuration reached without violations (" << chain(e.value("nearest_skeleton", nlohmann::json::array()))
        << "): object " << pose(nearest["object"]) << " (m, rad)\n";
}

}  // namespace lsp::planner
