// The server in-process with handlers that block on purpose: cancellation reaches a handler when its
// client leaves, requests in flight finish across a stop, workers run in parallel, and a client that
// never reads cannot hold a worker. Every wait is bounded; nothing measures time.
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "daemon_harness.hpp"
#include "planner/bench/load_generator.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "planner/rpc/rpc_server.hpp"
#include "planner/rpc/unix_socket.hpp"

using namespace lsp::planner;
using namespace lsp::planner::test;
using nlohmann::json;
using std::chrono::milliseconds;

namespace {

constexpr auto bound = std::chrono::seconds(10);  // upper limit of every wait below

// Shared by the handlers and the test thread.
struct Board {
  std::mutex m;
  std::condition_variable cv;
  int started = 0;
  bool release = false;
  bool saw_cancel = false;

  template <class Pred>
  bool wait_for(Pred pred) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, bound, pred);
  }
  void update(const std::function<void()>& f) {
    {
      std::lock_guard<std::mutex> lock(m);
      f();
    }
    cv.notify_all();
  }
};

// A server on a temporary socket, run on its own thread; stopped and joined on destruction.
struct Running {
  Dispatcher dispatcher;
  std::unique_ptr<RpcServer> server;
  std::thread thread;

  Running(const std::string& socket, Board& board, int threads, int idle_timeout_ms = 60000) {
    dispatcher.add("wait_cancel", [&board](const json&, const RequestContext& ctx) {
      board.update([&] { ++board.started; });
      const auto until = SteadyClock::now() + bound;
      while (!ctx.cancel_requested() && SteadyClock::now() < until) std::this_thread::sleep_for(milliseconds(1));
      board.update([&] { board.saw_cancel = ctx.cancel_requested(); });
      return json(true);
    });
    dispatcher.add("hold", [&board](const json&, const RequestContext&) {
      board.update([&] { ++board.started; });
      return json(board.wait_for([&] { return board.release; }));
    });
    dispatcher.add("rendezvous", [&board](const json&, const RequestContext&) {
      board.update([&] { ++board.started; });
      return json(board.wait_for([&] { return board.started >= 2; }));
    });
    dispatcher.add("big", [](const json&, const RequestContext&) { return json(std::string(1 << 20, 'b')); });
    ServerConfig config;
    config.socket_path = socket;
    config.threads = threads;
    config.idle_timeout_ms = idle_timeout_ms;
    server = std::make_unique<RpcServer>(config, dispatcher);
    thread = std::thread([this] { server->run(); });
  }
  ~Running() {
    server->request_stop();
    thread.join();
  }
};

}  // namespace

TEST_CASE("a handler learns that its client disconnected", "[daemon][server]") {
  TempDir dir;
  Board board;
  Running r(dir.file("s.sock"), board, 2);
  {
    Connection c(dir.file("s.sock"));
    c.send(request(1, "wait_cancel").dump() + "\n");
    REQUIRE(board.wait_for([&] { return board.started == 1; }));
  }  // closes the connection mid-request
  REQUIRE(board.wait_for([&] { return board.saw_cancel; }));
  Connection next(dir.file("s.sock"));
  CHECK(next.roundtrip(request(2, "status")).at("id") == 2);
}

TEST_CASE("a stop lets the request in flight finish and deliver its reply", "[daemon][server]") {
  TempDir dir;
  Board board;
  const std::string socket = dir.file("s.sock");
  Dispatcher dispatcher;
  dispatcher.add("hold", [&board](const json&, const RequestContext&) {
    board.update([&] { ++board.started; });
    return json(board.wait_for([&] { return board.release; }));
  });
  ServerConfig config;
  config.socket_path = socket;
  RpcServer server(config, dispatcher);
  std::thread loop([&] { server.run(); });

  Connection c(socket);
  c.send(request(1, "hold").dump() + "\n");
  REQUIRE(board.wait_for([&] { return board.started == 1; }));
  server.request_stop();
  // New connections are refused once the stop is under way (bounded poll).
  bool refused = false;
  for (int i = 0; i < 1000 && !refused; ++i) {
    try {
      connect_unix(socket);
      std::this_thread::sleep_for(milliseconds(10));
    } catch (const ConnectError&) {
      refused = true;
    }
  }
  CHECK(refused);
  board.update([&] { board.release = true; });
  const json reply = c.read_json();
  CHECK(reply.at("id") == 1);
  CHECK(reply.at("result") == true);
  loop.join();
  CHECK_FALSE(std::filesystem::exists(socket));
}

TEST_CASE("two workers serve two clients at the same time", "[daemon][server]") {
  TempDir dir;
  Board board;
  Running r(dir.file("s.sock"), board, 2);
  Connection a(dir.file("s.sock"));
  Connection b(dir.file("s.sock"));
  // Each handler waits for the other to start: with one worker both would time out and reply false.
  a.send(request(1, "rendezvous").dump() + "\n");
  b.send(request(2, "rendezvous").dump() + "\n");
  CHECK(a.read_json().at("result") == true);
  CHECK(b.read_json().at("result") == true);
}

TEST_CASE("a client that never reads its replies holds no worker and is closed when idle", "[daemon][server]") {
  TempDir dir;
  Board board;
  Running r(dir.file("s.sock"), board, 1, /*idle_timeout_ms=*/1500);
  Connection greedy(dir.file("s.sock"));
  std::string many;
  for (int i = 0; i < 50; ++i) many += request(i, "big").dump() + "\n";
  greedy.send(many);  // 50 MiB of replies requested, none read
  Connection polite(dir.file("s.sock"));
  for (int i = 0; i < 20; ++i) CHECK(polite.roundtrip(request(100 + i, "status")).at("id") == 100 + i);
  CHECK(greedy.closed_by_peer_within(milliseconds(10000)));
}

TEST_CASE("a second server on a live socket is refused; config is validated", "[daemon][server]") {
  TempDir dir;
  Board board;
  Running r(dir.file("s.sock"), board, 1);
  Dispatcher other;
  ServerConfig config;
  config.socket_path = dir.file("s.sock");
  REQUIRE_THROWS_AS(RpcServer(config, other), SocketInUse);
  Dispatcher bad;
  config.threads = 0;
  REQUIRE_THROWS_WITH(RpcServer(config, bad), Catch::Contains("threads: 0 is outside [1, 256]"));
  config.threads = 1;
  config.socket_path = dir.file(std::string(120, 'x'));
  Dispatcher long_path;
  REQUIRE_THROWS_WITH(RpcServer(config, long_path), Catch::Contains("the limit is 107"));
}

TEST_CASE("over the connection limit: the longest waiting idle client makes room; all busy gives server_busy",
          "[daemon][server]") {
  TempDir dir;
  Dispatcher dispatcher;
  std::atomic<bool> release{false};
  std::atomic<int> blocked{0};
  dispatcher.add("block", [&](const json&, const RequestContext& ctx) {
    ++blocked;
    while (!release && !ctx.should_stop()) std::this_thread::sleep_for(milliseconds(1));
    return json("released");
  });
  ServerConfig config;
  config.socket_path = dir.file("s.sock");
  config.max_connections = 2;
  config.threads = 2;
  RpcServer server(config, dispatcher);
  std::thread loop([&] { server.run(); });
  Connection a(config.socket_path);
  Connection b(config.socket_path);
  CHECK(b.roundtrip(request(1, "status")).at("result").at("connections") == 2);
  CHECK(a.roundtrip(request(2, "status")).at("id") == 2);  // a is now the more recent one
  // A third client: b, idle the longest, is told and closed; the new one is served.
  Connection c(config.socket_path);
  CHECK(c.roundtrip(request(3, "status")).at("result").at("connections_evicted") == 1);
  const json told = b.read_json();
  CHECK(told.at("error").at("code") == rpc_code::server_busy);
  CHECK(b.closed_by_peer_within(milliseconds(10000)));
  CHECK(a.roundtrip(request(4, "status")).at("id") == 4);
  // Both connections with a request running: nobody can be evicted, the newcomer is refused.
  a.send(request(5, "block").dump() + "\n");
  c.send(request(6, "block").dump() + "\n");
  for (int i = 0; i < 10000 && blocked < 2; ++i) std::this_thread::sleep_for(milliseconds(1));
  REQUIRE(blocked == 2);
  Connection d(config.socket_path);
  const json busy = d.read_json();
  CHECK(busy.at("error").at("code") == rpc_code::server_busy);
  CHECK(d.closed_by_peer_within(milliseconds(10000)));
  release = true;
  CHECK(a.read_json().at("result") == "released");
  CHECK(c.read_json().at("result") == "released");
  server.request_stop();
  loop.join();
}

TEST_CASE("run_load counts every request and every failure", "[daemon][server][load]") {
  TempDir dir;
  Board board;
  Running r(dir.file("s.sock"), board, 2);
  LoadConfig config;
  config.clients = 8;
  config.requests_per_client = 25;
  std::atomic<int> made{0};
  const RequestMaker status = [&](int, int, std::mt19937_64&) {
    ++made;
    return std::make_pair(std::string("status"), json::object());
  };
  const LoadReport ok = run_load(dir.file("s.sock"), config, status,
                                 [](const std::string&, const json& result) { return result.contains("uptime_s"); });
  CHECK(made == 200);
  CHECK(ok.requests == 200);
  CHECK(ok.failed == 0);
  CHECK(ok.first_errors.empty());
  CHECK(ok.p50_ms <= ok.p99_ms);

  const LoadReport rejected =
      run_load(dir.file("s.sock"), config, status, [](const std::string&, const json&) { return false; });
  CHECK(rejected.failed == 200);
  CHECK_THAT(rejected.first_errors.at(0), Catch::Contains("failed the check"));

  const LoadReport unknown = run_load(dir.file("s.sock"), config, [](int, int, std::mt19937_64&) {
    return std::make_pair(std::string("no_such"), json::object());
  });
  CHECK(unknown.failed == 200);
  CHECK_THAT(unknown.first_errors.at(0), Catch::Contains("-32601"));

  const LoadReport nobody = run_load(dir.file("nobody.sock"), config, status);
  CHECK(nobody.failed == 200);
  CHECK_THAT(nobody.first_errors.at(0), Catch::Contains("cannot connect"));
  config.clients = 0;
  REQUIRE_THROWS_WITH(run_load(dir.file("s.sock"), config, status), Catch::Contains("clients: 0 is outside [1, 1024]"));
}
