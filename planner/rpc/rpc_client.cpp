#include "planner/rpc/rpc_client.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace lsp::planner {

namespace {

using Clock = std::chrono::steady_clock;

// Waits for `events` on fd until `deadline`; false on timeout.
bool wait_for(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, events, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(left));
    if (rc > 0) return true;
    if (rc < 0 && errno != EINTR) throw TransportError(std::string("poll: ") + std::strerror(errno));
  }
}

}  // namespace

RpcClient::RpcClient(const std::string& socket_path, int timeout_ms)
    : fd_(connect_unix(socket_path)), timeout_ms_(timeout_ms) {
  if (timeout_ms < 1) throw std::invalid_argument("timeout_ms = " + std::to_string(timeout_ms) + ", must be >= 1");
}

void RpcClient::send_line(const std::string& line) {
  const std::string data = line + "\n";
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms_);
  std::size_t sent = 0;
  while (sent < data.size()) {
    const auto n = ::send(fd_.get(), data.data() + sent, data.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (!wait_for(fd_.get(), POLLOUT, deadline))
        throw TransportError("timed out after " + std::to_string(timeout_ms_) + " ms sending the request");
      continue;
    }
    throw TransportError(std::string("send: ") + std::strerror(errno));
  }
}

std::string RpcClient::read_line() {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms_);
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    if (!wait_for(fd_.get(), POLLIN, deadline))
      throw TransportError("no reply within " + std::to_string(timeout_ms_) + " ms");
    char chunk[65536];
    const auto n = ::recv(fd_.get(), chunk, sizeof(chunk), MSG_DONTWAIT);
    if (n > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(n));
    } else if (n == 0) {
      throw TransportError("the daemon closed the connection");
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      throw TransportError(std::string("recv: ") + std::strerror(errno));
    }
  }
}

void RpcClient::finish() {
  if (::shutdown(fd_.get(), SHUT_WR) != 0) throw TransportError(std::string("shutdown: ") + std::strerror(errno));
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms_);
  for (;;) {
    if (!wait_for(fd_.get(), POLLIN, deadline))
      throw TransportError("the daemon did not finish within " + std::to_string(timeout_ms_) + " ms");
    char chunk[4096];
    const auto n = ::recv(fd_.get(), chunk, sizeof(chunk), MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno == ECONNRESET)) return;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
      throw TransportError(std::string("recv: ") + std::strerror(errno));
  }
}

nlohmann::json RpcClient::call(const std::string& method, const nlohmann::json& params,
                               const NotificationHandler& on_notification) {
  const std::int64_t id = next_id_++;
  send_line(nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump());
  for (;;) {
    const std::string line = read_line();
    nlohmann::json response = nlohmann::json::parse(line, nullptr, false);
    if (response.is_discarded()) throw TransportError("the daemon sent a line that is not JSON");
    if (!response.is_object()) continue;
    if (!response.contains("id") && response.contains("method")) {
      if (on_notification) on_notification(response);
      continue;
    }
    if (response.contains("id") && response["id"] == id) return response;
    // An error with id null is about the connection itself (server busy, a line it could not read).
    if (response.contains("error") && response.value("id", nlohmann::json()).is_null()) return response;
    // Responses to earlier requests of this connection (e.g. ones that timed out) are skipped.
  }
}

}  // namespace lsp::planner
