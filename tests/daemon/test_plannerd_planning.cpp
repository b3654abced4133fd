// Integration: the real lsp-plannerd planning and verifying with a synthetic store (no training): the
// one bounded request path (deadline, cancellation on disconnect and on a second SIGTERM, work
// limits), the errors of a store that lacks a skill, and anytime results (plan.progress).
// Every wait is bounded; the deadlines tested are far below the work asked for.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/skills/skill.hpp"
#include "common/store/model_store.hpp"
#include "common/tt/optimize.hpp"
#include "daemon_harness.hpp"
#include "planner/rpc/rpc_client.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "tests/planner/planner_fixtures.hpp"

using namespace lsp::planner;
using namespace lsp::planner::test;
using nlohmann::json;
using std::chrono::milliseconds;

namespace {

using Clock = std::chrono::steady_clock;

int code_of(const json& r) { return r.at("error").at("code").get<int>(); }
std::string message_of(const json& r) { return r.at("error").at("message").get<std::string>(); }

const std::vector<std::string> all_skills{"push", "pivot", "pull", "pick", "place"};

// A store the daemon can plan and verify with: per skill the synthetic value of the planner tests,
// a constant advantage made into a policy model (it always picks the same action: rollouts run, they
// need not succeed) and the skill's parameters.
void write_synthetic_store(const std::string& dir, const std::vector<std::string>& skills = all_skills) {
  std::filesystem::create_directories(dir);
  for (const auto& name : skills) {
    lsp::store::Model m = synthetic_model(name);
    const auto skill = lsp::skills::make_skill(name);
    const lsp::tt::Grid grid = skill->state_grid().concat(skill->action_grid());
    m.tensors["advantage"] = {grid, lsp::tt::prepare_for_top_k(lsp::tt::TensorTrain::constant(grid.sizes(), 1.0), 0.0)};
    m.metadata = {{"skill_parameters", skill->parameters()}, {"policy", {{"top_k", 1}, {"refine", false}}}, {"value_units", "reward"}};
    lsp::store::save_model(lsp::store::model_path(dir, name), m);
  }
}

const json pm_target{{"object", {0.45, 0.1, 0.2, 0.0, 0.0, 0.0}}};
const json npm_target{{"object", {0.5, 0.2, 0.06, 1.5707963267948966, 0.0, nullptr}}};

// The first solution of a PM plan (five skills): what the verify requests below roll out.
json pm_verify_params(Connection& c) {
  const json plan = c.roundtrip(request(1, "plan", {{"domain", "pm"}, {"target", pm_target}, {"solutions", 1}, {"deadline_ms", 60000}}));
  INFO(plan.dump());
  REQUIRE(plan.contains("result"));
  REQUIRE(plan["result"]["solutions"].size() >= 1);
  const json& s = plan["result"]["solutions"][0];
  return {{"domain", "pm"}, {"target", pm_target}, {"actions", s["actions"]}, {"z", s["z"]}};
}

// Status until pred holds (bounded); the last status.
json status_until(const std::string& socket, const std::function<bool(const json&)>& pred, milliseconds limit = milliseconds(20000)) {
  const auto give_up = Clock::now() + limit;
  json s;
  int id = 5000;
  while (Clock::now() < give_up) {
    Connection c(socket);
    s = c.roundtrip(request(++id, "status")).at("result");
    if (pred(s)) return s;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return s;
}

std::uint64_t code_count(const json& status, int code) {
  const json& codes = status.at("error_codes");
  const std::string key = std::to_string(code);
  return codes.contains(key) ? codes[key].get<std::uint64_t>() : 0;
}

}  // namespace

TEST_CASE("verify goes through the bounded path: deadline, default deadline, step limit", "[daemon][integration][planning]") {
  TempDir dir;
  write_synthetic_store(dir.file("store"));
  // The default deadline is far below the work of 20000 steps per segment of a five-skill plan.
  Daemon d(dir, dir.file("d.sock"), {"--default-deadline-ms", "50"}, dir.file("store"), LSP_DOMAINS_DIR);
  REQUIRE(d.start());
  Connection c(d.socket());
  json v = pm_verify_params(c);

  // A short verification answers (its own deadline_ms is accepted, as for every method).
  v["steps"] = 5;
  v["deadline_ms"] = 60000;
  const json quick = c.roundtrip(request(2, "verify", v));
  INFO(quick.dump());
  REQUIRE(quick.contains("result"));
  CHECK(quick["result"]["steps"].size() == v["actions"].size());

  v["steps"] = 20000;
  v["deadline_ms"] = 20;
  const json explicit_deadline = c.roundtrip(request(3, "verify", v));
  CHECK(code_of(explicit_deadline) == rpc_code::deadline_exceeded);

  v.erase("deadline_ms");
  const json default_deadline = c.roundtrip(request(4, "verify", v));
  CHECK(code_of(default_deadline) == rpc_code::deadline_exceeded);

  v["steps"] = 10000000;
  const json too_many = c.roundtrip(request(5, "verify", v));
  CHECK(code_of(too_many) == rpc_code::invalid_params);
  CHECK(too_many.at("error").at("data").at("field") == "steps");

  v["steps"] = 5;
  v["deadline_ms"] = 60001;  // over the one-minute limit of plan and verify
  const json too_long = c.roundtrip(request(6, "verify", v));
  CHECK(code_of(too_long) == rpc_code::invalid_params);
  CHECK_THAT(message_of(too_long), Catch::Contains("deadline_ms") && Catch::Contains("(0, 60000]"));
}

TEST_CASE("a verify in flight is cancelled when its client hangs up, and by a second SIGTERM", "[daemon][integration][planning]") {
  TempDir dir;
  write_synthetic_store(dir.file("store"));
  Daemon d(dir, dir.file("d.sock"), {"--threads", "2"}, dir.file("store"), LSP_DOMAINS_DIR);
  REQUIRE(d.start());
  json v;
  {
    Connection c(d.socket());
    v = pm_verify_params(c);
  }
  v["steps"] = 20000;
  v["deadline_ms"] = 60000;
  const auto busy = [](const json& s) { return s.at("in_flight").get<int>() >= 2; };  // the verify and this status

  SECTION("the client hangs up") {
    {
      Connection c(d.socket());
      c.send(request(1, "verify", v).dump() + "\n");
      REQUIRE(busy(status_until(d.socket(), busy)));
    }
    const json s = status_until(d.socket(), [](const json& st) { return code_count(st, rpc_code::cancelled) == 1; });
    CHECK(code_count(s, rpc_code::cancelled) == 1);
    CHECK(s.at("methods").at("verify") == 1);
  }

  SECTION("two SIGTERMs") {
    Connection c(d.socket());
    c.send(request(1, "verify", v).dump() + "\n");
    REQUIRE(busy(status_until(d.socket(), busy)));
    d.process().signal(SIGTERM);
    // The first signal is handled once the socket refuses new clients; then the second one.
    const auto give_up = Clock::now() + milliseconds(10000);
    for (;;) {
      try {
        Connection probe(d.socket());
      } catch (const std::exception&) {
        break;
      }
      REQUIRE(Clock::now() < give_up);
      std::this_thread::sleep_for(milliseconds(10));
    }
    d.process().signal(SIGTERM);
    const json r = c.read_json(milliseconds(20000));
    REQUIRE(r.is_object());
    CHECK(r.at("id") == 1);
    CHECK(code_of(r) == rpc_code::cancelled);
    CHECK(d.process().wait(milliseconds(20000)) == 0);
  }
}

TEST_CASE("a store that lacks a skill: reload refused or reported, plans fail as not ready", "[daemon][integration][planning]") {
  TempDir dir;
  const std::string store = dir.file("store");
  write_synthetic_store(store);
  const json plan_npm = request(1, "plan", {{"domain", "npm"}, {"target", npm_target}, {"solutions", 1}});

  SECTION("without --allow-partial: a reload that loses a domain is refused, the old state kept") {
    Daemon d(dir, dir.file("d.sock"), {}, store, LSP_DOMAINS_DIR);
    REQUIRE(d.start());
    Connection c(d.socket());
    REQUIRE(c.roundtrip(plan_npm).contains("result"));
    std::filesystem::remove(lsp::store::model_path(store, "pull"));
    const json reload = c.roundtrip(request(2, "reload"));
    CHECK(code_of(reload) == rpc_code::reload_failed);
    CHECK_THAT(message_of(reload), Catch::Contains("pull.h5") && Catch::Contains("npm") && Catch::Contains("--allow-partial"));
    const json still = c.roundtrip(plan_npm);
    INFO(still.dump());
    CHECK(still.at("result").at("solutions").size() == 1);
    d.process().signal(SIGTERM);
    REQUIRE(d.process().wait(milliseconds(10000)) == 0);

    // Started on such a store it serves, says so in its log and listings, and plans there are refused
    // as not ready.
    Daemon again(dir, dir.file("d.sock"), {}, store, LSP_DOMAINS_DIR);
    REQUIRE(again.start());
    Connection c2(again.socket());
    CHECK_THAT(c2.roundtrip(request(3, "domains")).at("result").at("skipped").dump(), Catch::Contains("pull.h5"));
    CHECK(code_of(c2.roundtrip(plan_npm)) == rpc_code::not_ready);
    CHECK_THAT(again.log(), Catch::Contains("npm") && Catch::Contains("pull.h5"));
  }

  SECTION("with --allow-partial: the reload reports it and plans say the daemon is not ready") {
    Daemon d(dir, dir.file("d.sock"), {"--allow-partial"}, store, LSP_DOMAINS_DIR);
    REQUIRE(d.start());
    Connection c(d.socket());
    std::filesystem::remove(lsp::store::model_path(store, "pull"));
    const json reload = c.roundtrip(request(2, "reload"));
    REQUIRE(reload.contains("result"));
    CHECK_THAT(reload["result"]["skipped"].dump(), Catch::Contains("npm") && Catch::Contains("pull.h5"));
    const json plan = c.roundtrip(plan_npm);
    CHECK(code_of(plan) == rpc_code::not_ready);
    CHECK_THAT(message_of(plan), Catch::Contains("no model for skill(s) pull"));
    CHECK_FALSE(plan.at("error").contains("data"));  // no field of the request is blamed
    // Started on such a store, it says so in the skills listing.
    d.process().signal(SIGTERM);
    REQUIRE(d.process().wait(milliseconds(10000)) == 0);
    Daemon again(dir, dir.file("d.sock"), {"--allow-partial"}, store, LSP_DOMAINS_DIR);
    REQUIRE(again.start());
    Connection c2(again.socket());
    CHECK_THAT(c2.roundtrip(request(3, "skills")).at("result").at("skipped").dump(), Catch::Contains("pull.h5"));
    CHECK_THAT(again.log(), Catch::Contains("pull.h5"));
  }
}

TEST_CASE("plan with progress: notifications for each new solution and improvement, then the reply", "[daemon][integration][planning]") {
  TempDir dir;
  write_synthetic_store(dir.file("store"));
  Daemon d(dir, dir.file("d.sock"), {}, dir.file("store"), LSP_DOMAINS_DIR);
  REQUIRE(d.start());
  Connection c(d.socket());
  const json params{{"domain", "npm"}, {"target", npm_target}, {"solutions", 2}, {"seed", 1}, {"progress", true}};
  c.send(json{{"jsonrpc", "2.0"}, {"id", "p-1"}, {"method", "plan"}, {"params", params}}.dump() + "\n");
  std::vector<json> reports;
  json reply;
  for (;;) {
    const json line = c.read_json(milliseconds(30000));
    REQUIRE(line.is_object());
    if (line.contains("id")) {
      reply = line;
      break;
    }
    CHECK(line.at("jsonrpc") == "2.0");
    CHECK(line.at("method") == "plan.progress");
    CHECK(line.at("params").at("id") == "p-1");
    reports.push_back(line.at("params"));
  }
  CHECK(reply.at("id") == "p-1");
  REQUIRE(reply.contains("result"));
  const json& solutions = reply["result"]["solutions"];
  REQUIRE(solutions.size() >= 1);
  REQUIRE(!reports.empty());
  CHECK(reports.front().at("event") == "solution");

  // Per skeleton: one "solution" report first, then improvements with rising objectives; the reply's
  // solution is the best reported.
  std::map<std::string, std::vector<json>> by_skeleton;
  double last_ms = 0.0;
  for (const auto& r : reports) {
    const std::string key = r.at("solution").at("skeleton").dump();
    const std::string event = r.at("event");
    CHECK((event == "solution" || event == "improved"));
    CHECK((event == "solution") == by_skeleton[key].empty());
    if (!by_skeleton[key].empty())
      CHECK(r["solution"]["objective"].get<double>() > by_skeleton[key].back()["solution"]["objective"].get<double>());
    CHECK(r.at("elapsed_ms").get<double>() >= last_ms);
    last_ms = r["elapsed_ms"].get<double>();
    CHECK(r["solution"]["final_error"].get<double>() < 0.05);
    CHECK(r["solution"].contains("z"));
    by_skeleton[key].push_back(r);
  }
  for (const auto& s : solutions) {
    const auto it = by_skeleton.find(s.at("skeleton").dump());
    REQUIRE(it != by_skeleton.end());
    CHECK(s.at("objective").get<double>() == it->second.back().at("solution").at("objective").get<double>());
    CHECK(s.at("z") == it->second.back().at("solution").at("z"));
  }

  // The same plan without progress: no notification, the same result; a client that ignores
  // notifications gets its reply all the same.
  json quiet = params;
  quiet.erase("progress");
  const json plain = c.roundtrip(request(2, "plan", quiet));
  REQUIRE(plain.contains("result"));
  CHECK(plain["result"]["solutions"] == solutions);
  RpcClient client(d.socket(), 30000);
  const json ignored = client.call("plan", params);
  CHECK(ignored.at("result").at("solutions") == solutions);

  // lsp-plan plan --progress prints the reports, then the plan.
  Child lsp_plan({LSP_PLAN_PATH, "plan", "--socket", d.socket(), "--domain", "npm", "--target", "0.5,0.2,0.06,pi/2,0,_", "--solutions",
                  "2", "--seed", "1", "--progress"},
                 dir.file("plan.out"), dir.file("plan.err"));
  REQUIRE(lsp_plan.wait(milliseconds(30000)) == 0);
  const std::string out = read_file(dir.file("plan.out"));
  INFO(out + read_file(dir.file("plan.err")));
  const auto first_progress = out.find("progress ");
  REQUIRE(first_progress != std::string::npos);
  CHECK_THAT(out, Catch::Contains("new solution"));
  CHECK(first_progress < out.find("solution 1: "));
}
