// The symbolic start derived from poses (start.json per domain): each test's boundary, the
// defaults agreeing with problem.pddl, explicit symbolic_init winning, bad start.json entries.

#include <catch2/catch.hpp>

#include <cmath>

#include "planner/core/request.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;
using Catch::Matchers::Contains;
using nlohmann::json;

namespace {

const PlanningDomain& domain(const std::string& name) {
  static const std::map<std::string, PlanningDomain> d = [] {
    std::map<std::string, PlanningDomain> m;
    for (const char* n : {"npm", "ppm", "pm"}) m[n] = load_planning_domain(test::domains_dir() + "/" + n);
    return m;
  }();
  return d.at(name);
}

// The fact about `atom` at configuration x.
StartFact fact(const PlanningDomain& d, const Eigen::VectorXd& x, const std::string& atom) {
  for (const auto& f : derive_start_facts(d.start, d.geometry, x))
    if (f.atom == atom) return f;
  FAIL("no rule for " << atom);
  return {};
}

const double kHalfPi = 1.5707963267948966;

}  // namespace

TEST_CASE("every domain's default start derives problem.pddl's init", "[symbolic_start]") {
  for (const char* n : {"npm", "ppm", "pm"}) {
    const PlanningDomain& d = domain(n);
    INFO(n);
    REQUIRE_FALSE(d.start.empty());
    const auto facts = derive_start_facts(d.start, d.geometry, d.geometry.initial);
    CHECK(d.task.describe(apply_start_facts(d.start, facts, d.task.init)) == d.task.describe(d.task.init));
    // And from an empty base every derived atom is set as the problem has it.
    const auto derived = apply_start_facts(d.start, facts, d.task.empty_state());
    for (const auto& a : d.start.atoms) CHECK(derived.test(a.index) == d.task.init.test(a.index));
  }
}

TEST_CASE("PM: Reachable holds within the reach and not beyond, with the distance", "[symbolic_start]") {
  const PlanningDomain& d = domain("pm");
  Eigen::VectorXd x = d.geometry.initial;
  const StartFact far = fact(d, x, "(Reachable o)");  // the default block at (0.9, 0.1): 0.906 m
  CHECK_FALSE(far.holds);
  CHECK_THAT(far.reason, Contains("0.906 m") && Contains("beyond the 0.700 m reach"));
  x(kOx) = 0.5;
  const StartFact near = fact(d, x, "(Reachable o)");  // 0.510 m
  CHECK(near.holds);
  CHECK_THAT(near.reason, Contains("0.510 m") && Contains("within"));
  // The boundary: success_error beyond the reach still counts, twice that does not.
  const double r = d.geometry.scene.reach, tol = d.geometry.success_error;
  x(kOx) = r + 0.5 * tol, x(kOy) = 0.0;
  CHECK(fact(d, x, "(Reachable o)").holds);
  x(kOx) = r + 2 * tol;
  CHECK_FALSE(fact(d, x, "(Reachable o)").holds);
  // The hook: its handle's nearest point counts. At (1.2, 0) with yaw pi the handle runs to x = 0.8.
  x = d.geometry.initial;
  x(kTx) = 1.2, x(kTy) = 0.0, x(kTyaw) = M_PI;
  CHECK_FALSE(fact(d, x, "(Reachable t)").holds);
  CHECK_THAT(fact(d, x, "(Reachable t)").reason, Contains("0.800 m"));
  x(kTx) = 1.05;  // handle end at 0.65
  CHECK(fact(d, x, "(Reachable t)").holds);
  x(kTyaw) = 0.0;  // handle pointing away: the corner, 1.05 m, is nearest
  CHECK_FALSE(fact(d, x, "(Reachable t)").holds);
}

TEST_CASE("NPM: on the table, flush with the wall and on a side follow from the pose", "[symbolic_start]") {
  const PlanningDomain& d = domain("npm");
  Eigen::VectorXd x = d.geometry.initial;  // flat at (0.5, 0), yaw 0.3
  CHECK(fact(d, x, "(OnTable o)").holds);
  CHECK_FALSE(fact(d, x, "(AtWall o)").holds);
  CHECK_FALSE(fact(d, x, "(AfterFlip o)").holds);
  // Flush: the 0.12 m side against the wall at 0.35, a face parallel to it.
  x(kOy) = 0.35 - 0.06, x(kOyaw) = 0.0;
  CHECK(fact(d, x, "(AtWall o)").holds);
  x(kOyaw) = 0.3;  // turned: a corner sticks out, the face is not flush
  CHECK_FALSE(fact(d, x, "(AtWall o)").holds);
  x(kOyaw) = kHalfPi, x(kOy) = 0.35 - 0.06 - 0.1;  // 0.1 m from the wall
  const StartFact off = fact(d, x, "(AtWall o)");
  CHECK_FALSE(off.holds);
  CHECK_THAT(off.reason, Contains("0.100 m from the wall"));
  // Standing on a side (roll pi/2: 0.06 m high) is AfterFlip and still on the table; lifted is not.
  x = d.geometry.initial;
  x(kOroll) = kHalfPi, x(kOz) = 0.06;
  CHECK(fact(d, x, "(AfterFlip o)").holds);
  CHECK(fact(d, x, "(OnTable o)").holds);
  x(kOz) = 0.2;
  CHECK_FALSE(fact(d, x, "(OnTable o)").holds);
  CHECK_THAT(fact(d, x, "(OnTable o)").reason, Contains("0.140 m above its resting height 0.060 m"));
}

TEST_CASE("PPM: AtEdge holds once the cube overhangs the edge by the side grasp's margin", "[symbolic_start]") {
  const PlanningDomain& d = domain("ppm");
  Eigen::VectorXd x = d.geometry.initial;
  CHECK_FALSE(fact(d, x, "(AtEdge o)").holds);
  x(kOx) = 0.7 - 0.06 + 0.03, x(kOyaw) = 0.0;  // the edge rule's 3 cm overhang
  CHECK(fact(d, x, "(AtEdge o)").holds);
  CHECK_THAT(fact(d, x, "(AtEdge o)").reason, Contains("0.030 m past the table edge"));
}

TEST_CASE("requests: initial without symbolic_init derives, symbolic_init wins, neither keeps the problem's", "[symbolic_start][request]") {
  std::map<std::string, PlanningDomain> ds{{"pm", domain("pm")}};
  json j = {{"domain", "pm"}, {"target", {{"object", {0.45, 0.1, 0.2, 0, 0, 0}}}}};
  ParsedRequest r = parse_plan_request(j, ds);
  CHECK(r.symbolic_source == "problem");
  CHECK(r.start_facts.empty());
  CHECK(symbolic_start_json(r)["atoms"] == json(r.domain->task.describe(r.domain->task.init)));

  j["initial"] = {{"object", {0.5, 0.1, 0.025, 0, 0, 0}}};
  r = parse_plan_request(j, ds);
  CHECK(r.symbolic_source == "geometry");
  const json start = symbolic_start_json(r);
  CHECK(start["source"] == "geometry");
  CHECK(start["atoms"] == json({"(Reachable o)", "(Reachable t)", "(Graspable o)", "(OnTable o)", "(HandEmpty r)"}));
  REQUIRE(start["facts"].size() == 3);
  for (const auto& f : start["facts"]) CHECK(f["holds"] == true);  // block and hook within reach, block on the table
  const auto reach = std::find_if(start["facts"].begin(), start["facts"].end(), [](const json& f) { return f["atom"] == "(Reachable o)"; });
  REQUIRE(reach != start["facts"].end());
  CHECK((*reach)["holds"] == true);
  CHECK_THAT((*reach)["reason"].get<std::string>(), Contains("0.510 m from the robot base, within"));

  j["symbolic_init"] = {"(Graspable o)", "(HandEmpty r)"};
  r = parse_plan_request(j, ds);
  CHECK(r.symbolic_source == "request");
  CHECK(r.domain->task.describe(r.query.symbolic_init) == std::vector<std::string>{"(Graspable o)", "(HandEmpty r)"});
}

TEST_CASE("bad start.json entries name the entry and the allowed values", "[symbolic_start]") {
  const PlanningDomain& pm = domain("pm");
  const auto bad = [&](const json& j) {
    try {
      parse_start_rules(j, pm.task, pm.geometry, "start.json");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(bad(json::array()), Contains("start.json: expected an object with \"atoms\""));
  CHECK_THAT(bad({{"atoms", {{"(Reachable o)", {{"test", "nearby"}}}}}}), Contains("atoms.(Reachable o).test: unknown test 'nearby'") &&
                                                                            Contains("within_reach"));
  CHECK_THAT(bad({{"atoms", {{"(Flying o)", {{"test", "on_a_side"}}}}}}), Contains("(Flying o)"));
  CHECK_THAT(bad({{"atoms", {{"(OnTable o)", {{"test", "flush_with_wall"}}}}}}), Contains("does not apply: the scene has no wall"));
  CHECK_THAT(bad({{"atoms", {{"(Reachable t)", {{"test", "within_reach"}, {"part", "hook"}}}}}}), Contains("part: expected \"object\" or \"tool\""));
  CHECK_THAT(bad({{"atoms", {{"(OnTable o)", {{"test", "resting_on_table"}, {"speed", 1}}}}}}), Contains("speed: unknown key"));
  const PlanningDomain& npm = domain("npm");
  try {
    parse_start_rules({{"atoms", {{"(OnTable o)", {{"test", "within_reach"}}}}}}, npm.task, npm.geometry);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Contains("the scene has no reach"));
  }
}
