#pragma once
// The dispatch table: JSON-RPC method name -> thin handler. It parses and validates a framed line,
// calls the handler, builds the response (handlers only return a result or throw) and keeps the
// request statistics. Batches (JSON arrays of requests) are accepted and answered with an array of
// the non-notification responses, in order.

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/rpc/request_stats.hpp"

namespace lsp::planner {

using SteadyClock = std::chrono::steady_clock;

/// Where a request's notifications go (one JSON-RPC line each, no newline): the connection it came on.
using NotificationSink = std::function<void(std::string line)>;

/// What a handler knows about its request besides the params: when it must be done, whether it has
/// been abandoned, and how to talk to its client before the reply. Long handlers poll should_stop()
/// (or hand stop_callback() to library code) between steps, and call check() when they stop.
struct RequestContext {
  SteadyClock::time_point received{};  ///< when the request's line was complete
  SteadyClock::time_point deadline = SteadyClock::time_point::max();
  const std::atomic<bool>* cancelled = nullptr;  ///< set when the client went away or the daemon is forced down
  nlohmann::json id;                             ///< the request's id (null for a notification)
  const NotificationSink* sink = nullptr;        ///< null: nowhere to send notifications

  bool expired() const { return SteadyClock::now() >= deadline; }
  bool cancel_requested() const { return cancelled != nullptr && cancelled->load(std::memory_order_relaxed); }
  bool should_stop() const { return cancel_requested() || expired(); }
  /// should_stop() as a callback for library code; valid while the handler runs.
  std::function<bool()> stop_callback() const {
    return [this] { return should_stop(); };
  }
  /// Milliseconds left before the deadline (negative once passed).
  double remaining_ms() const;
  /// Throws RpcError(cancelled) or RpcError(deadline_exceeded) if the request should stop now.
  void check() const;
  /// Sends the notification {"jsonrpc": "2.0", "method", "params"} to the client now, ahead of the
  /// reply. Does nothing for a request that is itself a notification (its client expects nothing) or
  /// without a sink. Advisory: a client that does not read may miss some (see RpcServer).
  void notify(const std::string& method, const nlohmann::json& params) const;
};

/// A method: reads params (always a JSON object; absent params arrive as {}; the reserved
/// deadline_ms is taken out by the dispatcher), returns the result. Called concurrently from the
/// worker threads: it must be thread-safe.
using Handler = std::function<nlohmann::json(const nlohmann::json& params, const RequestContext& ctx)>;

/// The longest deadline any request may ask for: one hour, in ms.
inline constexpr int max_request_deadline_ms = 3600000;

/// What the one request path enforces for a method besides its own params checks.
struct MethodLimits {
  /// The longest deadline a request of this method may ask for, ms; the daemon's default deadline is
  /// capped to it too. [1, max_request_deadline_ms].
  int max_deadline_ms = max_request_deadline_ms;
};

struct DispatcherConfig {
  /// Deadline of a request that does not set params.deadline_ms, in ms from receipt; [1, 3600000].
  int default_deadline_ms = 10000;
  /// Number of most recent requests the latency percentiles cover; >= 1.
  std::size_t stats_window = 1024;
};

class Dispatcher {
 public:
  /// Largest params.deadline_ms a request may ask for (one hour); it may be any number in (0, this].
  static constexpr int max_deadline_ms = max_request_deadline_ms;
  /// Deepest array/object nesting accepted; deeper lines are refused before parsing (invalid_request)
  /// so that no handler ever copies or prints a structure deep enough to exhaust a worker's stack.
  static constexpr int max_nesting = 100;

  explicit Dispatcher(DispatcherConfig config = {});

  /// Registers `method`; throws std::invalid_argument if the name is empty or already taken or the
  /// limits are out of range, or std::logic_error once the table is frozen.
  void add(const std::string& method, Handler handler, MethodLimits limits = {});
  bool contains(const std::string& method) const { return handlers_.count(method) != 0; }
  std::vector<std::string> methods() const;
  /// After this the table is read-only, so workers read it without locks. The server calls it.
  void freeze() { frozen_ = true; }

  /// Handles one line: a request, a notification or a batch. Returns the response text (no newline),
  /// or nullopt when nothing is to be sent (notifications, batches of notifications). Every request
  /// takes this path: its deadline (params.deadline_ms, capped per method, or the default), the
  /// cancellation flag and the notification sink reach the handler in its RequestContext. Never
  /// throws for anything in the line.
  std::optional<std::string> handle_line(std::string_view line, SteadyClock::time_point received,
                                         const std::atomic<bool>* cancelled, const NotificationSink& sink = {}) const;
  /// The response to a line longer than `limit` bytes (invalid_request, id null); counted as an error.
  std::string oversize_response(std::size_t limit) const;

  const RequestStats& stats() const { return stats_; }
  const DispatcherConfig& config() const { return config_; }

 private:
  struct Method {
    Handler handler;
    MethodLimits limits;
  };
  std::optional<nlohmann::json> handle_request(const nlohmann::json& request, SteadyClock::time_point received,
                                               const std::atomic<bool>* cancelled, const NotificationSink& sink) const;
  nlohmann::json error_response(const nlohmann::json& id, int code, const std::string& message) const;

  DispatcherConfig config_;
  std::map<std::string, Method> handlers_;
  bool frozen_ = false;
  mutable RequestStats stats_;
};

}  // namespace lsp::planner
