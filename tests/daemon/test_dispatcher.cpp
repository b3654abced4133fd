// Dispatch and error mapping without sockets: every malformed request gets its JSON-RPC error code.
#include <atomic>
#include <chrono>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "planner/rpc/dispatcher.hpp"
#include "planner/rpc/params.hpp"
#include "planner/rpc/request_stats.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "planner/rpc/snapshot.hpp"

using namespace lsp::planner;
using nlohmann::json;

namespace {

struct Fixture {
  Dispatcher d{DispatcherConfig{/*default_deadline_ms=*/5000, /*stats_window=*/16}};
  std::atomic<bool> cancelled{false};
  int echo_calls = 0;
  SteadyClock::duration seen_budget{};

  Fixture() {
    d.add("echo", [this](const json& params, const RequestContext& ctx) {
      ++echo_calls;
      seen_budget = ctx.deadline - ctx.received;
      return json{{"params", params}};
    });
    d.add("typed", [](const json& params, const RequestContext&) {
      return json{{"n", require_param<int>(params, "n")}, {"x", optional_param<double>(params, "x", 0.5)}};
    });
    d.add("bad_input", [](const json&, const RequestContext&) -> json {
      throw std::invalid_argument("target: 7 values given, 6 expected");
    });
    d.add("bug", [](const json&, const RequestContext&) -> json { throw std::runtime_error("boom"); });
    d.add("raw_json_bug", [](const json& params, const RequestContext&) -> json { return params.at("missing"); });
    d.freeze();
  }

  json call(const std::string& line, SteadyClock::time_point received = SteadyClock::now()) {
    const auto out = d.handle_line(line, received, &cancelled);
    return out ? json::parse(*out) : json();
  }
};

int code_of(const json& response) { return response.at("error").at("code").get<int>(); }

}  // namespace

TEST_CASE("a valid request gets its result with its id", "[daemon][dispatch]") {
  Fixture f;
  const json r = f.call(R"({"jsonrpc":"2.0","id":"abc","method":"echo","params":{"a":1}})");
  CHECK(r.at("jsonrpc") == "2.0");
  CHECK(r.at("id") == "abc");
  CHECK(r.at("result").at("params").at("a") == 1);
  CHECK_FALSE(r.contains("error"));
  // Absent params reach the handler as {}.
  CHECK(f.call(R"({"jsonrpc":"2.0","id":2,"method":"echo"})").at("result").at("params") == json::object());
}

TEST_CASE("malformed requests get the right error codes and ids", "[daemon][dispatch]") {
  Fixture f;
  struct Case {
    std::string line;
    int code;
    json id;
    const char* message_part;
  };
  const Case cases[] = {
      {"{not json", rpc_code::parse_error, nullptr, "parse error"},
      {"5", rpc_code::invalid_request, nullptr, "must be a JSON object"},
      {R"("status")", rpc_code::invalid_request, nullptr, "must be a JSON object"},
      {R"({"jsonrpc":"2.0","id":3})", rpc_code::invalid_request, 3, "method is missing"},
      {R"({"jsonrpc":"2.0","id":4,"method":7})", rpc_code::invalid_request, 4, "method must be a string"},
      {R"({"jsonrpc":"1.0","id":5,"method":"echo"})", rpc_code::invalid_request, 5, "jsonrpc must be \"2.0\""},
      {R"({"id":6,"method":"echo"})", rpc_code::invalid_request, 6, "jsonrpc must be"},
      {R"({"jsonrpc":"2.0","id":{"x":1},"method":"echo"})", rpc_code::invalid_request, nullptr, "id must be"},
      {R"({"jsonrpc":"2.0","id":7,"method":"nope"})", rpc_code::method_not_found, 7, "method not found: 'nope'"},
      {R"({"jsonrpc":"2.0","id":8,"method":"echo","params":5})", rpc_code::invalid_request, 8,
       "params must be an object or an array"},
      {R"({"jsonrpc":"2.0","id":9,"method":"echo","params":[1,2]})", rpc_code::invalid_params, 9, "by-position"},
      {R"({"jsonrpc":"2.0","id":10,"method":"typed","params":{}})", rpc_code::invalid_params, 10,
       "n: required but missing"},
      {R"({"jsonrpc":"2.0","id":11,"method":"typed","params":{"n":"three"}})", rpc_code::invalid_params, 11,
       "n: expected an integer, got string"},
      {R"({"jsonrpc":"2.0","id":12,"method":"typed","params":{"n":2.5}})", rpc_code::invalid_params, 12,
       "n: expected an integer"},
      {R"({"jsonrpc":"2.0","id":13,"method":"echo","params":{"deadline_ms":"soon"}})", rpc_code::invalid_params, 13,
       "deadline_ms"},
      {R"({"jsonrpc":"2.0","id":14,"method":"echo","params":{"deadline_ms":0}})", rpc_code::invalid_params, 14,
       "deadline_ms: 0 is outside (0, 3600000]"},
      {R"({"jsonrpc":"2.0","id":15,"method":"bad_input"})", rpc_code::invalid_params, 15, "target: 7 values"},
      {R"({"jsonrpc":"2.0","id":16,"method":"bug"})", rpc_code::internal_error, 16, "boom"},
      {R"({"jsonrpc":"2.0","id":17,"method":"raw_json_bug"})", rpc_code::internal_error, 17, "internal error"},
      {"[]", rpc_code::invalid_request, nullptr, "empty batch"},
      {R"({"jsonrpc":"2.0","id":18,"method":"echo","params":{"x":)" + std::string(100, '[') + std::string(100, ']') + "}}",
       rpc_code::invalid_request, nullptr, "nested deeper than 100 levels"},
  };
  for (const auto& c : cases) {
    INFO(c.line);
    const json r = f.call(c.line);
    REQUIRE(r.is_object());
    CHECK(r.at("jsonrpc") == "2.0");
    CHECK(code_of(r) == c.code);
    CHECK(r.at("id") == c.id);
    CHECK_THAT(r.at("error").at("message").get<std::string>(), Catch::Contains(c.message_part));
  }
  CHECK(f.echo_calls == 0);
  // 99 levels inside params (101 with the request object and params) is refused, 98 (100) passes,
  // and brackets inside strings do not count.
  const std::string brackets_in_string = std::string(60, '[') + "\\\"" + std::string(60, '{');  // [..[\"{..{
  const std::string ok = R"({"jsonrpc":"2.0","id":19,"method":"echo","params":{"x":)" + std::string(98, '[') +
                         std::string(98, ']') + R"(,"s":")" + brackets_in_string + R"("}})";
  CHECK(f.call(ok).at("result").at("params").at("s") == std::string(60, '[') + "\"" + std::string(60, '{'));
  CHECK(f.echo_calls == 1);
  const std::string deep = R"({"jsonrpc":"2.0","id":20,"method":"echo","params":{"x":)" + std::string(99, '[') +
                           std::string(99, ']') + "}}";
  CHECK(code_of(f.call(deep)) == rpc_code::invalid_request);
}

TEST_CASE("invalid params name the field in the error data", "[daemon][dispatch]") {
  Fixture f;
  const json r = f.call(R"({"jsonrpc":"2.0","id":1,"method":"typed","params":{"n":1,"x":"far"}})");
  CHECK(code_of(r) == rpc_code::invalid_params);
  CHECK(r.at("error").at("data").at("field") == "x");
  CHECK(f.call(R"({"jsonrpc":"2.0","id":2,"method":"typed","params":{"n":3.0}})").at("result").at("n") == 3);
}

TEST_CASE("notifications run but get no reply, even on error; invalid requests always do", "[daemon][dispatch]") {
  Fixture f;
  CHECK(f.call(R"({"jsonrpc":"2.0","method":"echo"})").is_null());
  CHECK(f.echo_calls == 1);
  CHECK(f.call(R"({"jsonrpc":"2.0","method":"nope"})").is_null());
  CHECK(f.call(R"({"jsonrpc":"2.0","method":"bug"})").is_null());
  const json invalid = f.call(R"({"method":"echo"})");  // not a valid request, so not a notification
  CHECK(code_of(invalid) == rpc_code::invalid_request);
  CHECK(invalid.at("id").is_null());
}

TEST_CASE("batches answer each non-notification in order", "[daemon][dispatch]") {
  Fixture f;
  const json r = f.call(R"([{"jsonrpc":"2.0","id":1,"method":"echo"},
                            {"jsonrpc":"2.0","method":"echo"},
                            {"jsonrpc":"2.0","id":2,"method":"nope"},
                            3])");
  REQUIRE(r.is_array());
  REQUIRE(r.size() == 3);
  CHECK(r[0].at("id") == 1);
  CHECK(r[0].contains("result"));
  CHECK(code_of(r[1]) == rpc_code::method_not_found);
  CHECK(code_of(r[2]) == rpc_code::invalid_request);
  CHECK(f.echo_calls == 2);
  CHECK(f.call(R"([{"jsonrpc":"2.0","method":"echo"}])").is_null());
}

TEST_CASE("deadlines come from params.deadline_ms or the default, and are enforced before the call",
          "[daemon][dispatch]") {
  Fixture f;
  f.call(R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"deadline_ms":250}})");
  CHECK(f.seen_budget == std::chrono::milliseconds(250));
  f.call(R"({"jsonrpc":"2.0","id":2,"method":"echo"})");
  CHECK(f.seen_budget == std::chrono::milliseconds(5000));
  f.call(R"({"jsonrpc":"2.0","id":5,"method":"echo","params":{"deadline_ms":2.5}})");
  CHECK(f.seen_budget == std::chrono::microseconds(2500));

  // Received an hour ago with a 5 s budget: it waited past its deadline and must not run.
  const int calls = f.echo_calls;
  const json late = f.call(R"({"jsonrpc":"2.0","id":3,"method":"echo"})", SteadyClock::now() - std::chrono::hours(1));
  CHECK(code_of(late) == rpc_code::deadline_exceeded);
  CHECK(f.echo_calls == calls);

  f.cancelled = true;
  const json cancelled = f.call(R"({"jsonrpc":"2.0","id":4,"method":"echo"})");
  CHECK(code_of(cancelled) == rpc_code::cancelled);
  CHECK(f.echo_calls == calls);
}

TEST_CASE("the oversize reply and the statistics", "[daemon][dispatch]") {
  Fixture f;
  const json over = json::parse(f.d.oversize_response(1048576));
  CHECK(code_of(over) == rpc_code::invalid_request);
  CHECK(over.at("id").is_null());
  CHECK_THAT(over.at("error").at("message").get<std::string>(), Catch::Contains("1048576 bytes"));
  f.call(R"({"jsonrpc":"2.0","id":1,"method":"echo"})");
  f.call(R"({"jsonrpc":"2.0","id":2,"method":"echo"})");
  f.call(R"({"jsonrpc":"2.0","id":3,"method":"no_such_method"})");
  const json s = f.d.stats().to_json();
  CHECK(s.at("requests") == 4);
  CHECK(s.at("errors") == 2);
  CHECK(s.at("methods") == json{{"echo", 2}});  // unknown names are not counted per method
  CHECK(s.at("latency_ms").at("window") == 4);
}

TEST_CASE("the dispatch table refuses duplicates, empty names and late additions", "[daemon][dispatch]") {
  Dispatcher d;
  const Handler h = [](const json&, const RequestContext&) { return json(); };
  d.add("a", h);
  REQUIRE_THROWS_WITH(d.add("a", h), Catch::Contains("'a' is already registered"));
  REQUIRE_THROWS_WITH(d.add("", h), Catch::Contains("must not be empty"));
  d.freeze();
  REQUIRE_THROWS_WITH(d.add("b", h), Catch::Contains("frozen"));
  REQUIRE_THROWS_WITH(Dispatcher(DispatcherConfig{0, 16}), Catch::Contains("default_deadline_ms: 0 is outside [1, 3600000]"));
}

TEST_CASE("error_from_exception is the one mapping from exception types to codes", "[daemon][errors]") {
  const auto code = [](auto e) { return error_from_exception(std::make_exception_ptr(e)).code; };
  CHECK(code(RpcError(rpc_code::not_ready, "x")) == rpc_code::not_ready);
  CHECK(code(InvalidParams("f", "bad")) == rpc_code::invalid_params);
  CHECK(code(std::invalid_argument("x")) == rpc_code::invalid_params);
  CHECK(code(std::out_of_range("x")) == rpc_code::invalid_params);
  CHECK(code(std::domain_error("x")) == rpc_code::invalid_params);
  CHECK(code(std::runtime_error("x")) == rpc_code::internal_error);
  CHECK(code(42) == rpc_code::internal_error);
  const auto info = error_from_exception(std::make_exception_ptr(InvalidParams("target", "too far")));
  CHECK(info.message == "invalid params: target: too far");
  CHECK(to_json(info).at("data").at("field") == "target");
  CHECK_FALSE(to_json(RpcErrorInfo{rpc_code::internal_error, "m", nullptr}).contains("data"));
}

TEST_CASE("nearest-rank percentiles and the sliding window", "[daemon][stats]") {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);  // 1..100 shuffled by order: ranks are exact
  CHECK(percentile_nearest_rank(v, 50) == 50);
  CHECK(percentile_nearest_rank(v, 90) == 90);
  CHECK(percentile_nearest_rank(v, 99) == 99);
  CHECK(percentile_nearest_rank(v, 100) == 100);
  CHECK(percentile_nearest_rank(v, 0) == 1);
  CHECK(percentile_nearest_rank({}, 50) == 0);
  CHECK(percentile_nearest_rank({7.0}, 99) == 7.0);
  REQUIRE_THROWS_WITH(percentile_nearest_rank(v, 101), Catch::Contains("outside [0, 100]"));

  RequestStats stats(10);
  for (int i = 1; i <= 25; ++i) stats.record("m", i % 5 == 0, i);  // the window keeps 16..25
  const json j = stats.to_json();
  CHECK(j.at("requests") == 25);
  CHECK(j.at("errors") == 5);
  CHECK(j.at("latency_ms").at("window") == 10);
  CHECK(j.at("latency_ms").at("p50") == 20.0);  // rank ceil(0.5 * 10) = 5 of 16..25
  CHECK(j.at("latency_ms").at("p99") == 25.0);
}

TEST_CASE("a snapshot taken before a swap stays valid and unchanged", "[daemon][snapshot]") {
  Snapshot<int> s(std::make_shared<const int>(1));
  const auto before = s.get();
  s.set(std::make_shared<const int>(2));
  CHECK(*before == 1);
  CHECK(*s.get() == 2);
}

TEST_CASE("random and mutated lines always get a well-formed reply or none, never an exception",
          "[daemon][dispatch][fuzz]") {
  Fixture f;
  const std::vector<std::string> seeds{
      R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"a":[1,2,{"b":null}]}})",
      R"({"jsonrpc":"2.0","id":"x","method":"typed","params":{"n":3,"x":0.25,"deadline_ms":100}})",
      R"([{"jsonrpc":"2.0","id":1,"method":"echo"},{"jsonrpc":"2.0","method":"bug"}])",
  };
  const std::string alphabet = "{}[]\":,0123456789.-eE truefalsnul\\\x01\xff";
  std::mt19937_64 rng(20240611);
  const std::set<int> codes{rpc_code::parse_error,    rpc_code::invalid_request,   rpc_code::method_not_found,
                            rpc_code::invalid_params, rpc_code::internal_error,    rpc_code::deadline_exceeded,
                            rpc_code::cancelled};
  const auto well_formed = [&](const json& r) {
    if (!r.is_object() || r.value("jsonrpc", "") != "2.0" || !r.contains("id")) return false;
    if (r.contains("result")) return !r.contains("error");
    return r.contains("error") && r["error"].at("code").is_number_integer() && codes.count(r["error"]["code"].get<int>()) &&
           r["error"].at("message").is_string();
  };
  for (int trial = 0; trial < 3000; ++trial) {
    std::string line = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits && !line.empty(); ++e) {
      const std::size_t at = rng() % line.size();
      switch (rng() % 3) {
        case 0: line[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: line.erase(at, 1 + rng() % 8); break;
        default: line.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
      }
    }
    INFO(line);
    std::optional<std::string> out;
    REQUIRE_NOTHROW(out = f.d.handle_line(line, SteadyClock::now(), &f.cancelled));
    if (!out) continue;
    const json r = json::parse(*out);
    if (r.is_array()) {
      for (const auto& x : r) CHECK(well_formed(x));
    } else {
      CHECK(well_formed(r));
    }
  }
}

TEST_CASE("one path for every method: per-method deadline caps, deadline_ms kept from handlers, notifications",
          "[daemon][dispatch]") {
  Dispatcher d{DispatcherConfig{/*default_deadline_ms=*/5000, /*stats_window=*/16}};
  SteadyClock::duration budget{};
  json seen;
  d.add(
      "short",
      [&](const json& params, const RequestContext& ctx) {
        budget = ctx.deadline - ctx.received;
        seen = params;
        ctx.notify("short.progress", {{"id", ctx.id}, {"step", 1}});
        return json("done");
      },
      MethodLimits{100});
  REQUIRE_THROWS_WITH(d.add("bad", [](const json&, const RequestContext&) { return json(); }, MethodLimits{0}),
                      Catch::Contains("max_deadline_ms: 0 is outside [1, 3600000]"));
  d.freeze();
  std::vector<std::string> sent;
  const NotificationSink sink = [&](std::string line) { sent.push_back(std::move(line)); };
  const auto call = [&](const std::string& line) {
    const auto out = d.handle_line(line, SteadyClock::now(), nullptr, sink);
    return out ? json::parse(*out) : json();
  };

  // The daemon's default deadline is capped to the method's; a longer request is refused.
  CHECK(call(R"({"jsonrpc":"2.0","id":1,"method":"short","params":{"a":1}})").at("result") == "done");
  CHECK(budget == std::chrono::milliseconds(100));
  const json over = call(R"({"jsonrpc":"2.0","id":2,"method":"short","params":{"deadline_ms":200}})");
  CHECK(code_of(over) == rpc_code::invalid_params);
  CHECK_THAT(over.at("error").at("message").get<std::string>(), Catch::Contains("deadline_ms: 200 is outside (0, 100]"));
  // deadline_ms is the dispatcher's: the handler sees only its own params.
  call(R"({"jsonrpc":"2.0","id":3,"method":"short","params":{"deadline_ms":50,"a":2}})");
  CHECK(budget == std::chrono::milliseconds(50));
  CHECK(seen == json{{"a", 2}});
  // Notifications go to the sink ahead of the reply, naming the request; none for a notification.
  REQUIRE(sent.size() == 2);
  const json n = json::parse(sent.back());
  CHECK(n == json{{"jsonrpc", "2.0"}, {"method", "short.progress"}, {"params", {{"id", 3}, {"step", 1}}}});
  call(R"({"jsonrpc":"2.0","method":"short"})");
  CHECK(sent.size() == 2);
  // Without a sink nothing is sent and nothing fails.
  CHECK(json::parse(*d.handle_line(R"({"jsonrpc":"2.0","id":4,"method":"short"})", SteadyClock::now(), nullptr)).at("result") ==
        "done");
}
