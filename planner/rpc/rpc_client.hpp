#pragma once
// A blocking JSON-RPC client for one Unix-socket connection to lsp-plannerd, with a timeout on every
// wait. Used by lsp-plan and the tests.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/rpc/unique_fd.hpp"
#include "planner/rpc/unix_socket.hpp"

namespace lsp::planner {

/// The connection broke, the daemon closed it, or no reply came in time.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RpcClient {
 public:
  /// Connects to `socket_path` (throws ConnectError). timeout_ms: limit on each send and each reply
  /// wait, in ms, >= 1.
  RpcClient(const std::string& socket_path, int timeout_ms);

  /// Writes `line` and a newline (throws TransportError).
  void send_line(const std::string& line);
  /// Next line from the daemon without its newline; throws TransportError on timeout or end of stream.
  std::string read_line();
  /// Called with each notification (an object with "method" and no "id") that arrives while waiting.
  using NotificationHandler = std::function<void(const nlohmann::json& notification)>;

  /// Sends a request with a fresh integer id and returns the whole response object (result or error)
  /// whose id matches, or an error about the connection itself (id null, e.g. server busy); throws
  /// TransportError if none arrives or it is not JSON. Notifications that come first go to
  /// `on_notification` (dropped without one); each restarts the reply timeout.
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nlohmann::json::object(),
                      const NotificationHandler& on_notification = {});

  /// Says "nothing more to send" (shutdown of the write side) and waits for the daemon to close the
  /// connection, which it does once every line sent has been handled; replies still arriving are
  /// dropped. Throws TransportError on timeout. Makes notifications reliable.
  void finish();

  int fd() const { return fd_.get(); }

 private:
  UniqueFd fd_;
  int timeout_ms_;
  std::string buffer_;
  std::int64_t next_id_ = 1;
};

}  // namespace lsp::planner
