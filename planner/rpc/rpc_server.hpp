#pragma once
// The JSON-RPC server: one I/O thread polls the listening socket and every connection (non-blocking,
// per-connection buffers), complete lines go to a fixed worker pool, the Dispatcher turns each into a
// response, and the I/O thread writes it back. It adds the built-in `status` and `reload` methods.
//
// Per connection, requests are answered one at a time in order (open more connections for
// parallelism); while one is in flight the connection is not read further, so a client cannot queue
// unbounded work. A client that closes its socket abandons its requests (the one in flight is told
// through RequestContext::cancelled); one that stalls — half a line, or not reading its responses —
// is closed after the idle timeout, and a line must be complete within the line timeout however
// slowly its bytes drip in. When every connection slot is taken, a new client takes the slot of the
// connection that has waited longest without a complete request. No client can pin a worker:
// workers never do socket I/O.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/rpc/dispatcher.hpp"
#include "planner/rpc/unix_socket.hpp"

namespace lsp::planner {

class SignalPipe;
class WorkerPool;

struct ServerConfig {
  /// Path of the Unix socket to create (mode 0600); at most 107 bytes; required unless listen_fd is set.
  std::string socket_path;
  /// A listening socket to serve instead of creating socket_path (systemd socket activation); the
  /// server owns the descriptor from then on and leaves the socket file to its creator. -1: none.
  int listen_fd = -1;
  /// Worker threads running handlers; [1, 256].
  int threads = 2;
  /// Longest accepted message line in bytes (newline excluded); [1024, 1073741824]. Default 1 MiB.
  std::size_t max_message_bytes = std::size_t{1} << 20;
  /// A connection with no request in flight and no byte received or sent for this long is closed, in
  /// ms; [1, 86400000].
  int idle_timeout_ms = 60000;
  /// A line must be complete this long after its first byte arrived (time spent waiting for the
  /// connection's request in flight not counted), in ms; [1, 86400000]. Else the connection is closed.
  int line_timeout_ms = 10000;
  /// Notification bytes a connection may have unsent; a notification that would exceed it is dropped
  /// (the reply never is). [1024, 1073741824].
  std::size_t max_unsent_notification_bytes = std::size_t{1} << 20;
  /// Connections served at once; further ones get a server_busy error and are closed; [1, 4096].
  int max_connections = 256;
  /// On shutdown, how long to keep delivering finished responses to slow readers, in ms; [0, 60000].
  int shutdown_flush_ms = 2000;
};

/// Throws std::invalid_argument naming the first field out of its range.
void validate(const ServerConfig& config);

/// Loads the served state again and swaps it in; returns a summary for the `reload` reply. Throws to
/// report failure, in which case it must leave the previous state in place.
using ReloadHook = std::function<nlohmann::json()>;

class RpcServer {
 public:
  /// Validates `config`, registers `status` (and `reload` if `reload` is set) in `dispatcher`, freezes
  /// it and binds the socket — throws SocketInUse if a live daemon holds the path. Construct it before
  /// starting other threads that create files (the bind changes the umask for a moment).
  RpcServer(ServerConfig config, Dispatcher& dispatcher, ReloadHook reload = {});
  ~RpcServer();
  RpcServer(const RpcServer&) = delete;
  RpcServer& operator=(const RpcServer&) = delete;

  /// Serves until request_stop() or SIGTERM/SIGINT arrive through `signals` (SIGHUP runs the reload
  /// hook). Then it stops accepting, drops requests not yet started, lets the ones in flight finish,
  /// delivers their responses (for at most shutdown_flush_ms), closes every connection, removes the
  /// socket file and returns. A second stop signal cancels the requests still in flight.
  void run(const SignalPipe* signals = nullptr);

  /// Thread-safe; makes run() begin its shutdown.
  void request_stop();
  /// Runs the reload hook now (serialised with other reloads); throws RpcError(reload_failed).
  nlohmann::json reload();

  const std::string& socket_path() const { return listener_.path; }

 private:
  struct Connection;
  struct Completion {
    std::uint64_t connection = 0;
    std::optional<std::string> response;
    /// false: a notification sent while the request runs; true: the request is done.
    bool final = true;
  };

  nlohmann::json status() const;
  void post_completion(Completion completion);
  void wake();
  void accept_all(SteadyClock::time_point now);
  void read_some(Connection& c, SteadyClock::time_point now);
  void flush(Connection& c, SteadyClock::time_point now);
  void dispatch_next(Connection& c, SteadyClock::time_point now);
  void close_connection(Connection& c, const char* why);
  /// The connection to close so that a new client can be served: the one waiting longest without a
  /// complete request (nothing in flight, queued or unsent); null if every one is busy.
  Connection* eviction_candidate();
  void schedule_reload();

  ServerConfig config_;
  Dispatcher& dispatcher_;
  ReloadHook reload_hook_;
  ListeningSocket listener_;
  UniqueFd wake_fd_;
  std::unique_ptr<WorkerPool> pool_;
  SteadyClock::time_point started_;

  std::unordered_map<std::uint64_t, std::unique_ptr<Connection>> connections_;  // I/O thread only
  std::uint64_t next_connection_id_ = 1;
  std::atomic<std::size_t> open_connections_{0};
  std::atomic<std::size_t> in_flight_{0};
  std::atomic<bool> stop_requested_{false};
  bool stopping_ = false;
  SteadyClock::time_point accept_paused_until_{};

  std::mutex completions_mutex_;
  std::vector<Completion> completions_;

  std::mutex reload_mutex_;
  std::atomic<std::uint64_t> reloads_ok_{0};
  std::atomic<std::uint64_t> reloads_failed_{0};
  std::atomic<std::uint64_t> evicted_{0};
  std::atomic<std::uint64_t> line_timeouts_{0};
  std::atomic<std::uint64_t> notifications_dropped_{0};
  mutable std::mutex last_reload_error_mutex_;
  std::string last_reload_error_;
};

}  // namespace lsp::planner
