// The plan / verify service the daemon serves: built from store models and domain directories.

#include <catch2/catch.hpp>

#include "planner/core/service.hpp"
#include "planner_fixtures.hpp"

using namespace lsp::planner;
using nlohmann::json;

namespace {

std::shared_ptr<const PlanService> service() {
  std::vector<lsp::store::Model> models;
  for (const char* s : {"push", "pivot", "pull", "pick", "place"}) models.push_back(test::synthetic_model(s));
  return make_plan_service(models, {test::domains_dir() + "/npm", test::domains_dir() + "/pm", test::domains_dir() + "/nowhere"});
}

json npm_request() {
  return {{"domain", "npm"}, {"target", {{"object", {0.5, 0.0, 0.06, 1.5707963267948966, 0.0, 0.4}}}}, {"seed", 3}};
}

}  // namespace

TEST_CASE("the service plans and lists what it could not load", "[service]") {
  const auto s = service();
  CHECK(s->domains.size() == 2);
  CHECK(s->library.size() == 5);
  // The synthetic models carry no trainer metadata: no policy, so verification is unavailable.
  CHECK(s->models.empty());
  bool nowhere = false;
  for (const auto& k : s->skipped) nowhere = nowhere || k.find("nowhere") != std::string::npos;
  CHECK(nowhere);

  json req = npm_request();
  req["verify"] = true;
  const json out = serve_plan(*s, req, {}, 5000.0);
  REQUIRE(out["solutions"].size() >= 1);
  const json& sol = out["solutions"][0];
  CHECK(sol["verified"].is_null());
  CHECK(sol["z"].size() == 6);
  CHECK(sol["final_error"].get<double>() < 0.05);

  json v = npm_request();
  v["actions"] = sol["actions"];
  v["z"] = sol["z"];
  // Not the request's fault: the loaded store cannot roll these skills out.
  REQUIRE_THROWS_AS(serve_verify(*s, v), Unavailable);
  REQUIRE_THROWS_WITH(serve_verify(*s, v), Catch::Contains("no trained policy"));
  v["z"] = json::array({1.0});
  REQUIRE_THROWS_WITH(serve_verify(*s, v), Catch::Contains("z: expected an array of 6 numbers"));
  v["actions"] = {"fly"};
  REQUIRE_THROWS_WITH(serve_verify(*s, v), Catch::Contains("actions[0]") && Catch::Contains("unknown operator 'fly'"));
  json ppm = npm_request();
  ppm["domain"] = "ppm";
  REQUIRE_THROWS_WITH(serve_plan(*s, ppm), Catch::Contains("unknown domain 'ppm'"));
}
