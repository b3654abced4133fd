// Integration: the real lsp-plannerd and lsp-plan over a real Unix socket in a temporary directory.
// Every wait is bounded; nothing here measures time.
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "daemon_harness.hpp"
#include "common/store/model_store.hpp"
#include "planner/rpc/rpc_error.hpp"

using namespace lsp::planner;
using namespace lsp::planner::test;
using nlohmann::json;
using std::chrono::milliseconds;

namespace {

int code_of(const json& r) { return r.at("error").at("code").get<int>(); }

// The daemon is alive and well: a fresh connection gets a correct status reply.
bool answers_status(const std::string& socket) {
  Connection c(socket);
  const json r = c.roundtrip(request(424242, "status"));
  return r.is_object() && r.value("id", 0) == 424242 && r.contains("result") && r["result"].contains("uptime_s");
}

// Runs lsp-plan with args (and stdin from a file); returns its exit code (-1000 on timeout).
int run_plan(const TempDir& dir, const std::vector<std::string>& args, const std::string& stdin_text = "",
             std::string* out = nullptr, std::string* err = nullptr) {
  static int counter = 0;
  const std::string tag = std::to_string(++counter);
  write_file(dir.file("in" + tag), stdin_text);
  std::vector<std::string> argv{LSP_PLAN_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  Child child(argv, dir.file("out" + tag), dir.file("err" + tag), dir.file("in" + tag));
  const auto rc = child.wait(milliseconds(20000));
  if (out) *out = read_file(dir.file("out" + tag));
  if (err) *err = read_file(dir.file("err" + tag));
  return rc ? *rc : -1000;
}

}  // namespace

TEST_CASE("status round trip on a socket of mode 0600", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  struct stat st {};
  REQUIRE(::lstat(d.socket().c_str(), &st) == 0);
  CHECK(S_ISSOCK(st.st_mode));
  CHECK((st.st_mode & 0777) == 0600);

  Connection c(d.socket());
  const json first = c.roundtrip(request(1, "status"));
  REQUIRE(first.contains("result"));
  const json& s = first["result"];
  CHECK(s.at("uptime_s").get<double>() >= 0.0);
  CHECK(s.at("threads") == 2);
  CHECK(s.at("errors") == 0);
  for (const char* p : {"p50", "p90", "p99"}) CHECK(s.at("latency_ms").contains(p));
  // Several requests on one connection; counts cover the requests finished before this one.
  const json second = c.roundtrip(request(2, "status"));
  CHECK(second.at("id") == 2);
  CHECK(second.at("result").at("requests") == 1);
  CHECK(second.at("result").at("methods").at("status") == 1);
  const json skills = c.roundtrip(request(3, "skills"));
  CHECK(skills.at("result").at("skills") == json::array());
  const json domains = c.roundtrip(request(4, "domains"));
  CHECK(domains.at("result").at("domains") == json::array());
}

TEST_CASE("malformed input gets its JSON-RPC error and the daemon carries on", "[daemon][integration]") {
  TempDir dir;
  // Idle timeout short enough for the idle case, long enough that no active test connection sits idle
  // that long between its round trips even on a loaded machine.
  Daemon d(dir, dir.file("d.sock"), {"--idle-timeout-ms", "1500"});
  REQUIRE(d.start());

  SECTION("each bad line on one connection, each followed by a good request") {
    struct Case {
      std::string line;
      int code;
    };
    const std::vector<Case> cases{
        {"this is not json", rpc_code::parse_error},
        {R"({"jsonrpc":"2.0","id":1,"method":"status")", rpc_code::parse_error},  // truncated object
        {"42", rpc_code::invalid_request},
        {R"({"jsonrpc":"2.0","id":2})", rpc_code::invalid_request},                      // missing method
        {R"({"jsonrpc":"1.0","id":3,"method":"status"})", rpc_code::invalid_request},    // wrong version
        {R"({"jsonrpc":"2.0","id":4,"method":"no_such"})", rpc_code::method_not_found},  // unknown method
        {R"({"jsonrpc":"2.0","id":5,"method":"status","params":"x"})", rpc_code::invalid_request},
        {R"({"jsonrpc":"2.0","id":6,"method":"skills","params":{"name":3}})", rpc_code::invalid_params},
        {R"({"jsonrpc":"2.0","id":7,"method":"skills","params":{"name":"push"}})", rpc_code::invalid_params},
        {R"({"jsonrpc":"2.0","id":8,"method":"status","params":{"deadline_ms":-5}})", rpc_code::invalid_params},
    };
    Connection c(d.socket());
    int id = 1000;
    for (const auto& bad : cases) {
      INFO(bad.line);
      c.send(bad.line + "\n");
      const json r = c.read_json();
      REQUIRE(r.is_object());
      CHECK(code_of(r) == bad.code);
      CHECK(r.at("error").at("message").get<std::string>().size() > 0);
      const json good = c.roundtrip(request(++id, "status"));
      CHECK(good.at("id") == id);
      CHECK(good.contains("result"));
    }
    // A batch of non-objects: one invalid_request per element.
    c.send("[1,2]\n");
    const json non_objects = c.read_json();
    REQUIRE(non_objects.is_array());
    REQUIRE(non_objects.size() == 2);
    CHECK(code_of(non_objects[0]) == rpc_code::invalid_request);
    CHECK(code_of(non_objects[1]) == rpc_code::invalid_request);
    // A wrong-typed field is named in the error.
    const json named = c.roundtrip(json::parse(R"({"jsonrpc":"2.0","id":9,"method":"skills","params":{"name":3}})"));
    CHECK(named.at("error").at("data").at("field") == "name");
    // A notification gets no reply: the next line read answers the request after it.
    c.send(R"({"jsonrpc":"2.0","method":"status"})" "\n");
    CHECK(c.roundtrip(request(77, "status")).at("id") == 77);
    // A batch answers its requests in order, skipping notifications.
    c.send(json::array({request(80, "status"), json{{"jsonrpc", "2.0"}, {"method", "status"}}, request(81, "nope")})
               .dump() +
           "\n");
    const json batch = c.read_json();
    REQUIRE(batch.is_array());
    REQUIRE(batch.size() == 2);
    CHECK(batch[0].at("id") == 80);
    CHECK(code_of(batch[1]) == rpc_code::method_not_found);
  }

  SECTION("a 2 MiB message is refused without closing the connection") {
    Connection c(d.socket());
    const std::string huge = R"({"jsonrpc":"2.0","id":1,"method":"status","params":{"pad":")" +
                             std::string(2u << 20, 'a') + "\"}}\n";
    c.send(huge);
    const json r = c.read_json();
    REQUIRE(r.is_object());
    CHECK(code_of(r) == rpc_code::invalid_request);
    CHECK(r.at("id").is_null());
    CHECK_THAT(r.at("error").at("message").get<std::string>(), Catch::Contains("1048576 bytes"));
    CHECK(c.roundtrip(request(2, "status")).at("id") == 2);
  }

  SECTION("half a line then disconnect") {
    {
      Connection c(d.socket());
      c.send(R"({"jsonrpc":"2.0","id":1,"meth)");
    }
    CHECK(answers_status(d.socket()));
  }

  SECTION("half a line then idle: closed after the idle timeout") {
    Connection c(d.socket());
    c.send(R"({"jsonrpc":"2.0","id":1,"meth)");
    CHECK(c.closed_by_peer_within(milliseconds(10000)));
    CHECK(answers_status(d.socket()));
  }

  SECTION("disconnect with requests queued and in flight") {
    {
      Connection c(d.socket());
      json batch = json::array();
      for (int i = 0; i < 200; ++i) batch.push_back(request(i, "domains"));
      std::string lines;
      for (int i = 0; i < 20; ++i) lines += batch.dump() + "\n";
      c.send(lines);
    }
    CHECK(answers_status(d.socket()));
  }

  CHECK(d.process().running());
  d.process().signal(SIGTERM);
  CHECK(d.process().wait(milliseconds(10000)) == 0);
}

TEST_CASE("16 concurrent clients all get correct answers", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"), {"--threads", "2"});
  REQUIRE(d.start());
  constexpr int clients = 16;
  constexpr int per_client = 50;
  std::atomic<int> correct{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < clients; ++t) {
    threads.emplace_back([&, t] {
      try {
        Connection c(d.socket());
        for (int i = 0; i < per_client; ++i) {
          const int id = t * 1000 + i;
          const char* method = i % 2 ? "skills" : "status";
          const json r = c.roundtrip(request(id, method));
          const bool ok = r.is_object() && r.value("id", -1) == id && r.contains("result") &&
                          (i % 2 ? r["result"].contains("skills") : r["result"].contains("uptime_s"));
          if (ok) ++correct;
        }
      } catch (const std::exception&) {
        // counted as incorrect
      }
    });
  }
  for (auto& th : threads) th.join();
  CHECK(correct == clients * per_client);
  Connection c(d.socket());
  const json s = c.roundtrip(request(1, "status")).at("result");
  CHECK(s.at("requests") == clients * per_client);
  CHECK(s.at("errors") == 0);
}

TEST_CASE("reload swaps the state, keeps it on failure, and loses no request under load",
          "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  Connection c(d.socket());
  const json ok = c.roundtrip(request(1, "reload"));
  REQUIRE(ok.contains("result"));
  CHECK(ok.at("result").at("generation") == 2);

  // A domain file that cannot be parsed: the reload fails, names the file, and the old state stays.
  std::filesystem::create_directories(dir.file("domains/broken"));
  write_file(dir.file("domains/broken/domain.pddl"), "(define (domain broken) (:action");
  const json failed = c.roundtrip(request(2, "reload"));
  CHECK(code_of(failed) == rpc_code::reload_failed);
  CHECK_THAT(failed.at("error").at("message").get<std::string>(), Catch::Contains("broken"));
  const json after = c.roundtrip(request(3, "domains"));
  CHECK(after.at("result").at("generation") == 2);
  CHECK(after.at("result").at("domains") == json::array());
  const json st = c.roundtrip(request(4, "status")).at("result");
  CHECK(st.at("reloads").at("ok") == 1);
  CHECK(st.at("reloads").at("failed") == 1);
  CHECK_THAT(st.at("reloads").at("last_error").get<std::string>(), Catch::Contains("broken"));
  std::filesystem::remove_all(dir.file("domains/broken"));

  // SIGHUP reloads too (generation 3); poll status, bounded.
  d.process().signal(SIGHUP);
  bool reloaded = false;
  for (int i = 0; i < 500 && !reloaded; ++i) {
    reloaded = c.roundtrip(request(5, "skills")).at("result").at("generation") == 3;
    if (!reloaded) std::this_thread::sleep_for(milliseconds(10));
  }
  CHECK(reloaded);

  // Under load: 4 clients querying while another reloads 30 times; every request is answered.
  std::atomic<bool> done{false};
  std::atomic<int> answered{0}, sent{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 4; ++t) {
    clients.emplace_back([&, t] {
      try {
        Connection cc(d.socket());
        for (int i = 0; !done || i < 20; ++i) {
          const int id = t * 100000 + i;
          ++sent;
          const json r = cc.roundtrip(request(id, "skills"));
          if (r.value("id", -1) == id && r.contains("result")) ++answered;
        }
      } catch (const std::exception&) {
      }
    });
  }
  int reloads_ok = 0;
  {
    Connection rc(d.socket());
    for (int i = 0; i < 30; ++i) reloads_ok += rc.roundtrip(request(9000 + i, "reload")).contains("result");
  }
  done = true;
  for (auto& th : clients) th.join();
  CHECK(reloads_ok == 30);
  CHECK(answered == sent);
  CHECK(sent >= 80);
}

TEST_CASE("SIGTERM finishes, removes the socket and exits 0; SIGINT too", "[daemon][integration]") {
  TempDir dir;
  for (const int sig : {SIGTERM, SIGINT}) {
    Daemon d(dir, dir.file("d.sock"));
    REQUIRE(d.start());
    Connection idle(d.socket());  // an open idle connection must not hold the shutdown
    Connection half(d.socket());
    half.send("{\"jsonrpc\":");
    d.process().signal(sig);
    CHECK(d.process().wait(milliseconds(10000)) == 0);
    CHECK_FALSE(std::filesystem::exists(d.socket()));
    CHECK_THAT(d.log(), Catch::Contains("stopped"));
  }
}

TEST_CASE("a stale socket is replaced; a live daemon makes a second one refuse", "[daemon][integration]") {
  TempDir dir;
  const std::string path = dir.file("d.sock");
  {
    // A socket file whose owner is gone, as a killed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strcpy(addr.sun_path, path.c_str());
    REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
    ::close(fd);
    REQUIRE(std::filesystem::is_socket(path));
  }
  Daemon first(dir, path);
  REQUIRE(first.start());
  CHECK(answers_status(path));
  CHECK_THAT(first.log(), Catch::Contains("stale"));

  TempDir other;
  Daemon second(other, path);
  second.launch();
  CHECK(second.process().wait(milliseconds(10000)) == 1);
  CHECK_THAT(second.log(), Catch::Contains("another daemon is already listening"));
  CHECK(answers_status(path));  // the first is untouched

  // A killed daemon leaves its socket file; the next one replaces it.
  first.process().signal(SIGKILL);
  REQUIRE(first.process().wait(milliseconds(10000)).has_value());
  CHECK(std::filesystem::exists(path));
  Daemon third(dir, path);
  REQUIRE(third.start());
  CHECK(answers_status(path));
}

TEST_CASE("the daemon refuses to start on a non-socket file or a missing directory", "[daemon][integration]") {
  TempDir dir;
  write_file(dir.file("plain"), "not a socket");
  Daemon on_file(dir, dir.file("plain"));
  CHECK_FALSE(on_file.start());
  CHECK(on_file.process().wait(milliseconds(10000)) == 1);
  CHECK_THAT(on_file.log(), Catch::Contains("is not a socket"));
  CHECK(read_file(dir.file("plain")) == "not a socket");

  std::filesystem::create_directories(dir.file("domains/broken"));
  write_file(dir.file("domains/broken/domain.pddl"), "(define");
  Daemon bad_domain(dir, dir.file("b.sock"));
  CHECK_FALSE(bad_domain.start());
  CHECK(bad_domain.process().wait(milliseconds(10000)) == 1);
  CHECK_THAT(bad_domain.log(), Catch::Contains("broken"));
  CHECK_FALSE(std::filesystem::exists(dir.file("b.sock")));

  Daemon partial(dir, dir.file("p.sock"), {"--allow-partial"});
  REQUIRE(partial.start());
  Connection c(dir.file("p.sock"));
  const json r = c.roundtrip(request(1, "domains"));
  REQUIRE(r.at("result").at("skipped").size() == 1);
  CHECK_THAT(r.at("result").at("skipped")[0].get<std::string>(), Catch::Contains("broken"));
}

TEST_CASE("lsp-plan exit codes and output", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  const std::string sock = d.socket();
  std::string out, err;
  {
    // --wait-ms lets a script start the daemon and wait for it: a second daemon comes up meanwhile.
    TempDir late_dir;
    Daemon late(late_dir, late_dir.file("late.sock"));
    late.launch();
    CHECK(run_plan(late_dir, {"status", "--wait-ms", "10000", "--socket", late.socket()}) == 0);
  }
  CHECK(run_plan(dir, {"status", "--socket", sock}, "", &out) == 0);
  CHECK_THAT(out, Catch::Contains("uptime"));
  CHECK(run_plan(dir, {"status", "--json", "--socket", sock}, "", &out) == 0);
  CHECK(json::parse(out).contains("latency_ms"));
  CHECK(run_plan(dir, {"skills", "--socket", sock}, "", &out) == 0);
  CHECK_THAT(out, Catch::Contains("no skills loaded"));
  CHECK(run_plan(dir, {"raw", "--socket", sock}, R"({"jsonrpc":"2.0","id":5,"method":"status"})", &out) == 0);
  CHECK(json::parse(out).at("id") == 5);
  // A notification through raw is handled before lsp-plan returns: this reload is generation 2.
  CHECK(run_plan(dir, {"raw", "--socket", sock}, R"({"jsonrpc":"2.0","method":"reload"})", &out) == 0);
  CHECK(out.empty());
  CHECK(Connection(sock).roundtrip(request(6, "skills")).at("result").at("generation") == 2);
  CHECK(run_plan(dir, {"raw", "skills", "--socket", sock}, R"({"name":"nope"})", &out) == 1);
  CHECK(code_of(json::parse(out)) == rpc_code::invalid_params);
  CHECK(run_plan(dir, {"raw", "--socket", sock}, "{oops", nullptr, &err) == 2);
  CHECK_THAT(err, Catch::Contains("not valid JSON"));
  CHECK(run_plan(dir, {"status", "--bogus-flag", "--socket", sock}) == 2);
  CHECK(run_plan(dir, {"status"}) == 2);  // --socket missing
  CHECK(run_plan(dir, {"status", "--socket", dir.file("nobody.sock")}, "", nullptr, &err) == 3);
  CHECK_THAT(err, Catch::Contains("cannot connect"));
  CHECK(run_plan(dir, {"status", "--wait-ms", "50", "--socket", dir.file("nobody.sock")}) == 3);
  CHECK(run_plan(dir, {"load", "--clients", "4", "--requests", "10", "--json", "--socket", sock}, "", &out) == 0);
  CHECK(json::parse(out).at("requests") == 40);
  CHECK(json::parse(out).at("failed") == 0);
  CHECK(run_plan(dir, {"load", "--method", "nope", "--clients", "2", "--requests", "3", "--socket", sock}, "", &out) == 1);
  CHECK_THAT(out, Catch::Contains("6 failed"));
  CHECK(run_plan(dir, {"load", "--params", "[1]", "--socket", sock}) == 2);
  CHECK(run_plan(dir, {"reload", "--socket", sock}, "", &out) == 0);
  CHECK_THAT(out, Catch::Contains("generation  3"));
}


TEST_CASE("skills serves the store's models; a corrupt model fails reload and start", "[daemon][integration]") {
  TempDir dir;
  const std::string store = dir.file("store");
  std::filesystem::create_directories(store);
  lsp::store::Model model;
  model.skill = "push";
  const lsp::tt::Grid grid({lsp::tt::Axis::continuous("x", -1.0, 1.0, 5), lsp::tt::Axis::categorical("face", {0, 1, 2, 3})});
  model.tensors["value"] = {grid, lsp::tt::TensorTrain::constant({5, 4}, 1.0)};
  model.metadata = {{"metrics", {{"success_rate", 0.96}}}, {"dt", 0.01}, {"value_units", "reward"}};
  lsp::store::save_model(lsp::store::model_path(store, "push"), model);

  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  Connection c(d.socket());
  const json all = c.roundtrip(request(1, "skills")).at("result");
  REQUIRE(all.at("skills").size() == 1);
  const json& push = all.at("skills")[0];
  CHECK(push.at("name") == "push");
  CHECK(push.at("metadata").at("metrics").at("success_rate") == 0.96);
  CHECK(push.at("tensors").at("value").at("dims") == 2);
  CHECK(push.at("tensors").at("value").at("axes")[1].at("kind") == "categorical");
  CHECK(c.roundtrip(request(2, "skills", {{"name", "push"}})).at("result").at("skills").size() == 1);

  std::string out;
  CHECK(run_plan(dir, {"skills", "--socket", d.socket()}, "", &out) == 0);
  CHECK_THAT(out, Catch::Contains("push") && Catch::Contains("success_rate=0.96"));

  write_file(store + "/broken.h5", "this is not HDF5");
  const json failed = c.roundtrip(request(3, "reload"));
  CHECK(code_of(failed) == rpc_code::reload_failed);
  CHECK_THAT(failed.at("error").at("message").get<std::string>(), Catch::Contains("broken.h5"));
  CHECK(c.roundtrip(request(4, "skills")).at("result").at("skills").size() == 1);  // old state kept
  d.process().signal(SIGTERM);
  REQUIRE(d.process().wait(milliseconds(10000)) == 0);

  Daemon refused(dir, dir.file("d.sock"));
  CHECK_FALSE(refused.start());
  CHECK(refused.process().wait(milliseconds(10000)) == 1);
  CHECK_THAT(refused.log(), Catch::Contains("broken.h5"));
}
TEST_CASE("a method name cut inside a UTF-8 character keeps its reply's id and its batch", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  Connection c(d.socket());
  // 63 ASCII bytes and a two-byte character: the 64-byte cut of the error message falls inside it.
  const std::string name = std::string(63, 'm') + "\xC3\xA9";
  const json alone = c.roundtrip(request(7, name));
  REQUIRE(alone.is_object());
  CHECK(alone.at("id") == 7);
  CHECK(code_of(alone) == rpc_code::method_not_found);
  CHECK_THAT(alone.at("error").at("message").get<std::string>(), Catch::Contains(std::string(63, 'm') + "..."));
  CHECK(alone.at("error").at("data").at("method") == std::string(63, 'm'));
  const json batch = c.roundtrip(json::array({request(1, "status"), request(2, name), request(3, "skills")}));
  REQUIRE(batch.is_array());
  REQUIRE(batch.size() == 3);
  CHECK(batch[0].at("id") == 1);
  CHECK(batch[0].contains("result"));
  CHECK(batch[1].at("id") == 2);
  CHECK(code_of(batch[1]) == rpc_code::method_not_found);
  CHECK(batch[2].at("id") == 3);
  CHECK(batch[2].contains("result"));
}

TEST_CASE("a line with a NUL byte is refused whole, not run up to the NUL", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  Connection c(d.socket());
  c.send(std::string(R"({"jsonrpc":"2.0","id":1,"method":"status"})") + '\0' + " garbage {]\n");
  const json r = c.read_json();
  REQUIRE(r.is_object());
  CHECK(code_of(r) == rpc_code::parse_error);
  CHECK(r.at("id").is_null());
  CHECK_THAT(r.at("error").at("message").get<std::string>(), Catch::Contains("NUL byte at offset 42"));
  // Nothing ran: the status counters saw one request, the refused line, and no status.
  const json s = c.roundtrip(request(2, "status")).at("result");
  CHECK(s.at("requests") == 1);
  CHECK_FALSE(s.at("methods").contains("status"));
}

TEST_CASE("integer ids up to 64 bits are echoed exactly; wider ones are refused", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"));
  REQUIRE(d.start());
  Connection c(d.socket());
  for (const std::string id : {"18446744073709551615", "-9223372036854775808", "9007199254740993"}) {
    c.send(R"({"jsonrpc":"2.0","id":)" + id + R"(,"method":"status"})" "\n");
    const auto line = c.read_line();
    REQUIRE(line);
    CHECK_THAT(*line, Catch::Contains("\"id\":" + id + ","));
    CHECK_THAT(*line, Catch::Contains("\"result\""));
  }
  c.send(R"({"jsonrpc":"2.0","id":123456789012345678901234567890,"method":"status"})" "\n");
  const json wide = c.read_json();
  REQUIRE(wide.is_object());
  CHECK(code_of(wide) == rpc_code::invalid_request);
  CHECK(wide.at("id").is_null());
  CHECK_THAT(wide.at("error").at("message").get<std::string>(), Catch::Contains("too large to be echoed exactly"));
  CHECK(c.roundtrip(request(5, "status")).at("id") == 5);
}

TEST_CASE("a line dripped byte by byte is closed at the line timeout", "[daemon][integration]") {
  TempDir dir;
  // The idle timeout never fires on a connection that sends a byte every 50 ms; the line timeout must.
  Daemon d(dir, dir.file("d.sock"), {"--line-timeout-ms", "400", "--idle-timeout-ms", "600000"});
  REQUIRE(d.start());
  Connection c(d.socket());
  const std::string drip = R"({"jsonrpc":"2.0","id":1,"method":"status","params":{"pad":")" + std::string(400, 'a');
  bool closed = false;
  for (std::size_t i = 0; i < drip.size() && !closed; ++i) {
    try {
      c.send(drip.substr(i, 1));
    } catch (const std::runtime_error&) {
      closed = true;  // EPIPE: the daemon closed it
      break;
    }
    closed = c.closed_by_peer_within(milliseconds(50));
  }
  CHECK(closed);
  Connection other(d.socket());
  const json s = other.roundtrip(request(2, "status"));
  CHECK(s.at("result").at("line_timeouts") == 1);
}

TEST_CASE("connections full of half lines do not lock a new client out", "[daemon][integration]") {
  TempDir dir;
  Daemon d(dir, dir.file("d.sock"), {"--max-connections", "256", "--idle-timeout-ms", "600000"});
  REQUIRE(d.start());
  std::vector<std::unique_ptr<Connection>> slow;
  for (int i = 0; i < 256; ++i) {
    slow.push_back(std::make_unique<Connection>(d.socket()));
    slow.back()->send(R"({"jsonrpc":"2.0","id":)" + std::to_string(i));
  }
  // Every slot is taken by a client that has not finished its line: a new client is served, in the
  // slot of the one that has waited longest, and so is the next.
  std::vector<std::unique_ptr<Connection>> fresh;  // kept open: each newcomer needs a slot of its own
  for (int k = 0; k < 2; ++k) {
    fresh.push_back(std::make_unique<Connection>(d.socket()));
    const json r = fresh.back()->roundtrip(request(1000 + k, "status"));
    REQUIRE(r.is_object());
    CHECK(r.at("id") == 1000 + k);
    REQUIRE(r.contains("result"));
    CHECK(r.at("result").at("connections_evicted").get<int>() >= 1 + k);
  }
  Connection last(d.socket());
  CHECK(last.roundtrip(request(2000, "status")).at("result").at("connections").get<int>() <= 256);
  CHECK(d.process().running());
}
