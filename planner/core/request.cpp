#include "planner/core/request.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/base/text.hpp"
#include "planner/core/optimizer.hpp"
#include "planner/core/search_registry.hpp"
#include "planner/pddl/parse_error.hpp"

namespace lsp::planner {
namespace {

struct Part {
  const char* name;
  int first, size;
};

std::vector<Part> parts(const DomainGeometry& g) {
  std::vector<Part> p{{"object", kOx, 6}, {"end_effector", kEx, 6}};
  if (g.has_tool) p.push_back({"tool", kTx, 3});
  return p;
}

std::string names(const std::vector<Part>& ps) {
  std::string s;
  for (const auto& p : ps) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

double finite_number(const nlohmann::json& v, const std::string& field) {
  if (!v.is_number()) throw RequestError(field, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw RequestError(field, "must be a finite number");
  return x;
}

// Reads a configuration object into x (parts given overwrite x); scored (if non-null) collects the
// coordinates given (non-null entries). Every value is checked against the workspace.
void read_configuration(const nlohmann::json& j, const std::string& field, const DomainGeometry& g, Eigen::VectorXd& x,
                        std::vector<int>* scored) {
  if (!j.is_object()) throw RequestError(field, "expected an object with parts " + names(parts(g)));
  const auto ps = parts(g);
  for (const auto& [k, v] : j.items()) {
    const auto it = std::find_if(ps.begin(), ps.end(), [&](const Part& p) { return k == p.name; });
    if (it == ps.end()) throw RequestError(field + "." + k, "unknown part; domain " + g.domain + " has " + names(ps));
    const std::string f = field + "." + k;
    if (!v.is_array() || static_cast<int>(v.size()) != it->size)
      throw RequestError(f, "expected an array of " + std::to_string(it->size) + " numbers, got " +
                                (v.is_array() ? std::to_string(v.size()) + " entries" : v.dump()));
    for (int i = 0; i < it->size; ++i) {
      const std::string fi = f + "[" + std::to_string(i) + "]";
      const int c = it->first + i;
      if (v[i].is_null() && scored) continue;  // not scored
      const double val = finite_number(v[i], fi);
      const double tol = 1e-9;
      if (val < g.workspace_lo(c) - tol || val > g.workspace_hi(c) + tol)
        throw RequestError(fi, coord_name(c) + " = " + std::to_string(val) + " is outside the workspace [" +
                                   std::to_string(g.workspace_lo(c)) + ", " + std::to_string(g.workspace_hi(c)) + "]");
      x(c) = val;
      if (scored) scored->push_back(c);
    }
  }
}

std::vector<std::string> string_list(const nlohmann::json& v, const std::string& field) {
  if (!v.is_array()) throw RequestError(field, "expected an array of strings, got " + v.dump());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) throw RequestError(field + "[" + std::to_string(i) + "]", "expected a string, got " + v[i].dump());
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

long integer(const nlohmann::json& v, const std::string& field, long lo, long hi) {
  if (!v.is_number_integer() && !(v.is_number() && std::floor(v.get<double>()) == v.get<double>()))
    throw RequestError(field, "expected an integer, got " + v.dump());
  const double x = v.get<double>();
  if (!inside(x, static_cast<double>(lo), static_cast<double>(hi))) throw RequestError(field, outside_text(x, static_cast<double>(lo), static_cast<double>(hi)));
  return static_cast<long>(x);
}

nlohmann::json vec_json(const Eigen::VectorXd& x, int first, int n) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < n; ++i) a.push_back(x(first + i));
  return a;
}

}  // namespace

double request_number(const nlohmann::json& v, const std::string& field, double lo, double hi, bool lo_open) {
  if (!v.is_number()) throw RequestError(field, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x) || !inside(x, lo, hi, lo_open)) throw RequestError(field, outside_text(x, lo, hi, lo_open));
  return x;
}

ParsedRequest parse_plan_request(const nlohmann::json& j, const std::map<std::string, PlanningDomain>& domains) {
  if (!j.is_object()) throw RequestError("params", "expected a JSON object");
  static const std::set<std::string> known{"domain", "initial", "target", "symbolic_init", "symbolic_goal", "mode", "solutions",
                                           "max_iterations", "seed", "deadline_ms", "optimizer", "lambda", "verify", "converge",
                                           "explain", "progress"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k))
      throw RequestError(k, "unknown field; allowed: domain, initial, target, symbolic_init, symbolic_goal, mode, solutions, "
                            "max_iterations, seed, deadline_ms, optimizer, lambda, verify, converge, explain, progress");
  if (!j.contains("domain") || !j["domain"].is_string()) throw RequestError("domain", "missing or not a string");
  const std::string dn = j["domain"].get<std::string>();
  const auto dit = domains.find(dn);
  if (dit == domains.end()) {
    std::string all;
    for (const auto& [k, v] : domains) all += (all.empty() ? "" : ", ") + k;
    throw RequestError("domain", "unknown domain '" + dn + "'; known: " + (all.empty() ? "(none)" : all));
  }
  ParsedRequest r;
  r.domain = &dit->second;
  const DomainGeometry& g = r.domain->geometry;
  PlanQuery& q = r.query;

  q.initial = g.initial;
  if (j.contains("initial")) read_configuration(j["initial"], "initial", g, q.initial, nullptr);
  if (!j.contains("target")) throw RequestError("target", "missing (the parts of the final configuration that are scored)");
  q.target.value = q.initial;
  read_configuration(j["target"], "target", g, q.target.value, &q.target.scored);
  if (q.target.scored.empty()) throw RequestError("target", "scores nothing: give at least one number");
  std::sort(q.target.scored.begin(), q.target.scored.end());

  const pddl::Task& task = r.domain->task;
  try {
    q.symbolic_init = task.init;
    if (j.contains("symbolic_init")) {
      q.symbolic_init = task.state_from_atoms(string_list(j["symbolic_init"], "symbolic_init"), "symbolic_init");
      r.symbolic_source = "request";
    } else if (j.contains("initial") && !r.domain->start.empty()) {
      r.start_facts = derive_start_facts(r.domain->start, g, q.initial);
      q.symbolic_init = apply_start_facts(r.domain->start, r.start_facts, task.init);
      r.symbolic_source = "geometry";
    }
  } catch (const RequestError&) {
    throw;
  } catch (const std::exception& e) {
    throw RequestError("symbolic_init", e.what());
  }
  if (j.contains("symbolic_goal")) {
    try {
      q.symbolic_goal = task.goal_from_literals(string_list(j["symbolic_goal"], "symbolic_goal"), "symbolic_goal");
    } catch (const RequestError&) {
      throw;
    } catch (const std::exception& e) {
      throw RequestError("symbolic_goal", e.what());
    }
  }
  // Without "mode", a request with a symbolic goal is the STAP-style baseline's, one without LSP's.
  q.search = q.symbolic_goal ? "stap" : "lsp";
  if (j.contains("mode")) {
    const auto& m = j["mode"];
    if (!m.is_string()) throw RequestError("mode", "expected one of " + join(search_names()) + ", got " + m.dump());
    q.search = m.get<std::string>();
  }
  const SearchEntry* search = find_search(q.search);
  if (!search) throw RequestError("mode", "unknown \"" + q.search + "\"; allowed: " + join(search_names()));
  if (search->needs_symbolic_goal && !q.symbolic_goal)
    throw RequestError("symbolic_goal", "mode " + q.search + " needs a symbolic goal");
  if (j.contains("solutions")) q.solutions = static_cast<int>(integer(j["solutions"], "solutions", 1, 100));
  if (j.contains("max_iterations")) q.max_iterations = static_cast<int>(integer(j["max_iterations"], "max_iterations", 1, 1000000));
  if (j.contains("seed")) {
    const auto& s = j["seed"];
    if (s.is_number_unsigned()) q.seed = s.get<std::uint64_t>();
    else q.seed = static_cast<std::uint64_t>(integer(s, "seed", 0, std::numeric_limits<long>::max()));
  }
  if (j.contains("deadline_ms")) {
    const double d = finite_number(j["deadline_ms"], "deadline_ms");
    if (!(d > 0)) throw RequestError("deadline_ms", "must be > 0, got " + j["deadline_ms"].dump());
    q.deadline_ms = d;
  }
  if (j.contains("optimizer")) {
    const auto& o = j["optimizer"];
    const auto& names = optimizer_names();
    if (!o.is_string() || std::find(names.begin(), names.end(), o.get<std::string>()) == names.end()) {
      std::string allowed;
      for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
      throw RequestError("optimizer", "expected one of " + allowed + ", got " + o.dump());
    }
    q.optimizer = o.get<std::string>();
  }
  if (j.contains("lambda")) {
    q.lambda = finite_number(j["lambda"], "lambda");
    if (q.lambda < 0) throw RequestError("lambda", "must be >= 0, got " + j["lambda"].dump());
  }
  if (j.contains("converge")) {
    if (!j["converge"].is_boolean()) throw RequestError("converge", "expected true or false, got " + j["converge"].dump());
    q.converge = j["converge"].get<bool>();
  }
  if (j.contains("explain")) {
    if (!j["explain"].is_boolean()) throw RequestError("explain", "expected true or false, got " + j["explain"].dump());
    r.explain = j["explain"].get<bool>();
  }
  if (j.contains("verify")) {
    if (!j["verify"].is_boolean()) throw RequestError("verify", "expected true or false, got " + j["verify"].dump());
    r.verify = j["verify"].get<bool>();
  }
  if (j.contains("progress")) {
    if (!j["progress"].is_boolean()) throw RequestError("progress", "expected true or false, got " + j["progress"].dump());
    r.progress = j["progress"].get<bool>();
  }
  return r;
}

nlohmann::json symbolic_start_json(const ParsedRequest& r) {
  nlohmann::json facts = nlohmann::json::array();
  for (const auto& f : r.start_facts) facts.push_back({{"atom", f.atom}, {"holds", f.holds}, {"reason", f.reason}});
  return {{"source", r.symbolic_source}, {"atoms", r.domain->task.describe(r.query.symbolic_init)}, {"facts", std::move(facts)}};
}

nlohmann::json configuration_to_json(const Eigen::VectorXd& x, const DomainGeometry& g) {
  nlohmann::json o;
  for (const auto& p : parts(g)) o[p.name] = vec_json(x, p.first, p.size);
  return o;
}

nlohmann::json solution_to_json(const Solution& s, const DomainGeometry& g) {
  nlohmann::json o;
  o["skeleton"] = s.skeleton;
  o["actions"] = s.actions;
  o["subgoals"] = nlohmann::json::array();
  for (const auto& x : s.evaluation.subgoals) o["subgoals"].push_back(configuration_to_json(x, g));
  o["values"] = s.evaluation.values;
  o["objective"] = s.evaluation.objective;
  o["final_error"] = s.evaluation.final_error;
  o["violation"] = s.evaluation.violation;
  o["verified"] = s.verified ? nlohmann::json(*s.verified) : nlohmann::json(nullptr);
  return o;
}

nlohmann::json result_to_json(const PlanResult& r, const DomainGeometry& g) {
  nlohmann::json o;
  o["solutions"] = nlohmann::json::array();
  for (const auto& s : r.solutions) o["solutions"].push_back(solution_to_json(s, g));
  o["stats"] = {{"iterations", r.stats.iterations},
                {"optimizer_calls", r.stats.optimizer_calls},
                {"screened", r.stats.screened},
                {"optimizer_ms", r.stats.optimizer_ms},
                {"approximation_ms", r.stats.approximation_ms},
                {"inference_ms", r.stats.inference_ms},
                {"elapsed_ms", r.stats.elapsed_ms},
                {"first_solution_ms", r.stats.first_solution_ms >= 0 ? nlohmann::json(r.stats.first_solution_ms) : nlohmann::json(nullptr)},
                {"status", r.stats.status}};
  return o;
}

}  // namespace lsp::planner
