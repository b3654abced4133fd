// Plan request validation (messages name the field) and the result JSON.

#include <catch2/catch.hpp>

#include <cmath>

#include "planner/core/request.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;
using nlohmann::json;

namespace {

const std::map<std::string, PlanningDomain>& domains() {
  static const std::map<std::string, PlanningDomain> d = [] {
    std::map<std::string, PlanningDomain> m;
    for (const char* n : {"npm", "ppm", "pm"}) m[n] = load_planning_domain(test::domains_dir() + "/" + n);
    return m;
  }();
  return d;
}

json npm_request() {
  return {{"domain", "npm"}, {"target", {{"object", {0.5, 0.0, 0.06, 1.5707963267948966, 0.0, 0.4}}}}, {"seed", 3}};
}

}  // namespace

TEST_CASE("a valid request is converted with defaults", "[request]") {
  const ParsedRequest r = parse_plan_request(npm_request(), domains());
  REQUIRE(r.domain->name == "npm");
  CHECK(r.query.initial == r.domain->geometry.initial);
  CHECK(r.query.target.scored == std::vector<int>{kOx, kOy, kOz, kOroll, kOpitch, kOyaw});
  CHECK(r.query.search == "lsp");
  CHECK(r.query.solutions == 5);
  CHECK(r.query.max_iterations == 100);
  CHECK(r.query.lambda == 100.0);
  CHECK(r.query.seed == 3);
  CHECK(r.query.optimizer == "cem-md");
  CHECK_FALSE(r.query.deadline_ms);
  CHECK(r.query.converge);

  json j = npm_request();
  j["target"]["object"] = {0.5, 0.0, nullptr, nullptr, nullptr, 0.4};  // position and yaw only
  j["symbolic_goal"] = {"(AfterFlip o)", "(not (AtWall o))"};
  const ParsedRequest s = parse_plan_request(j, domains());
  CHECK(s.query.target.scored == std::vector<int>{kOx, kOy, kOyaw});
  CHECK(s.query.search == "stap");
  REQUIRE(s.query.symbolic_goal);
}

TEST_CASE("invalid requests name the offending field", "[request]") {
  auto bad = [](json j, const std::string& field, const std::string& text) {
    INFO(j.dump());
    try {
      parse_plan_request(j, domains());
      FAIL("accepted");
    } catch (const RequestError& e) {
      CHECK(e.field() == field);
      CHECK_THAT(e.what(), Catch::Contains(text));
    }
  };
  json j = npm_request();
  j["domain"] = "kitchen";
  bad(j, "domain", "unknown domain 'kitchen'");
  j = npm_request();
  j["colour"] = 1;
  bad(j, "colour", "unknown field");
  j = npm_request();
  j["target"]["object"] = {0.5, 0.0, 0.06};
  bad(j, "target.object", "expected an array of 6 numbers");
  j = npm_request();
  j["target"]["object"][0] = 3.0;
  bad(j, "target.object[0]", "outside the workspace");
  j = npm_request();
  j["target"]["tool"] = {0.0, 0.0, 0.0};
  bad(j, "target.tool", "unknown part");
  j = npm_request();
  j["initial"] = {{"end_effector", {0.4, 0.0, 0.04, 0.0, 0.0, std::nan("")}}};
  bad(j, "initial.end_effector[5]", "finite");
  j = npm_request();
  j.erase("target");
  bad(j, "target", "missing");
  j = npm_request();
  j["symbolic_goal"] = {"(AtWal o)"};
  bad(j, "symbolic_goal", "AtWal");
  j = npm_request();
  j["optimizer"] = "annealing";
  bad(j, "optimizer", "cem-md, shooting, ttgo");
  j = npm_request();
  j["solutions"] = 0;
  bad(j, "solutions", "outside [1, 100]");
  j = npm_request();
  j["deadline_ms"] = -5;
  bad(j, "deadline_ms", "> 0");
  j = npm_request();
  j["lambda"] = -1;
  bad(j, "lambda", ">= 0");
  j = npm_request();
  j["mode"] = "stap";
  bad(j, "symbolic_goal", "needs a symbolic goal");
  j = npm_request();
  j["mode"] = "astar";  // the allowed names come from the search registry
  bad(j, "mode", "allowed: lsp, stap");
  j = npm_request();
  j["converge"] = "no";
  bad(j, "converge", "true or false");
}

TEST_CASE("plan results serialise with every documented field", "[request]") {
  const auto lib = test::synthetic_library();
  const ParsedRequest r = parse_plan_request(npm_request(), domains());
  const PlanResult res = plan(*r.domain, lib, r.query);
  const json out = result_to_json(res, r.domain->geometry);
  REQUIRE(out["solutions"].size() >= 1);
  const json& s = out["solutions"][0];
  for (const char* k : {"skeleton", "subgoals", "values", "objective", "final_error", "verified"}) CHECK(s.contains(k));
  CHECK(s["subgoals"].size() == s["skeleton"].size());
  CHECK(s["values"].size() == s["skeleton"].size());
  CHECK(s["subgoals"][0]["object"].size() == 6);
  CHECK(s["verified"].is_null());
  for (const char* k : {"iterations", "optimizer_calls", "elapsed_ms"}) CHECK(out["stats"].contains(k));
}
