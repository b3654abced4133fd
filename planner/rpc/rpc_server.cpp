#include "planner/rpc/rpc_server.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <deque>

#include <spdlog/spdlog.h>

#include "common/base/text.hpp"
#include "planner/rpc/line_framer.hpp"
#include "planner/rpc/rpc_error.hpp"
#include "planner/rpc/signal_pipe.hpp"
#include "planner/rpc/wire_text.hpp"
#include "planner/rpc/worker_pool.hpp"

namespace lsp::planner {

namespace {

constexpr std::size_t read_chunk_bytes = 64 * 1024;


int ms_until(SteadyClock::time_point now, SteadyClock::time_point t) {
  if (t <= now) return 0;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t - now).count() + 1;  // round up
  return static_cast<int>(std::min<long long>(ms, 60'000));
}

}  // namespace

struct RpcServer::Connection {
  struct Pending {
    Frame frame;
    SteadyClock::time_point received;
  };

  Connection(std::uint64_t id_, UniqueFd fd_, std::size_t max_line, SteadyClock::time_point now)
      : id(id_), fd(std::move(fd_)), framer(max_line), last_activity(now) {}

  std::uint64_t id;
  UniqueFd fd;
  LineFramer framer;
  std::deque<Pending> pending;  // complete lines not yet dispatched
  std::string out;              // response bytes not yet written
  std::size_t out_sent = 0;
  bool in_flight = false;
  bool read_eof = false;    // the client will send nothing more
  bool rdhup_seen = false;  // stop asking poll for POLLRDHUP (level-triggered: it would spin)
  bool closing = false;     // erased by the next sweep
  SteadyClock::time_point last_activity;
  SteadyClock::time_point line_started;  // when the unfinished line's first byte came (or reading resumed)
  std::shared_ptr<std::atomic<bool>> cancel;  // of the request in flight

  bool mid_line() const { return framer.buffered() > 0 || framer.discarding(); }
  // Nothing in flight, queued or unsent: what it is waiting for is its own client.
  bool waiting_for_client() const { return !in_flight && pending.empty() && out.empty(); }
};

namespace {

// One error line sent without blocking to a connection about to be closed; it may not arrive.
void send_parting_error(int fd, int code, const std::string& message) {
  const std::string line =
      wire_text({{"jsonrpc", "2.0"}, {"id", nullptr}, {"error", to_json(RpcErrorInfo{code, message, nullptr})}}) + "\n";
  [[maybe_unused]] const auto n = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

}  // namespace

void validate(const ServerConfig& c) {
  if (c.socket_path.empty() && c.listen_fd < 0) throw std::invalid_argument("socket_path must not be empty");
  lsp::check_range("threads", c.threads, 1, 256);
  lsp::check_range("max_message_bytes", static_cast<double>(c.max_message_bytes), 1024, static_cast<double>(std::size_t{1} << 30));
  lsp::check_range("idle_timeout_ms", c.idle_timeout_ms, 1, 86'400'000);
  lsp::check_range("line_timeout_ms", c.line_timeout_ms, 1, 86'400'000);
  lsp::check_range("max_unsent_notification_bytes", static_cast<double>(c.max_unsent_notification_bytes), 1024, static_cast<double>(std::size_t{1} << 30));
  lsp::check_range("max_connections", c.max_connections, 1, 4096);
  lsp::check_range("shutdown_flush_ms", c.shutdown_flush_ms, 0, 60'000);
}

RpcServer::RpcServer(ServerConfig config, Dispatcher& dispatcher, ReloadHook reload)
    : config_(std::move(config)), dispatcher_(dispatcher), reload_hook_(std::move(reload)) {
  validate(config_);
  dispatcher_.add("status", [this](const nlohmann::json&, const RequestContext&) { return status(); });
  if (reload_hook_)
    dispatcher_.add("reload", [this](const nlohmann::json&, const RequestContext&) { return this->reload(); });
  dispatcher_.freeze();

  wake_fd_.reset(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
  if (!wake_fd_) throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
  // Before the pool exists: no thread sees the umask change of the bind.
  listener_ = config_.listen_fd >= 0 ? adopt_listening_socket(config_.listen_fd) : listen_unix(config_.socket_path);
  pool_ = std::make_unique<WorkerPool>(config_.threads);
  started_ = SteadyClock::now();
  spdlog::info("listening on '{}' with {} worker thread(s)", listener_.path, config_.threads);
}

RpcServer::~RpcServer() {
  if (pool_) pool_->shutdown();
  remove_socket_file(listener_);  // no-op once run() removed it
}

void RpcServer::request_stop() {
  stop_requested_ = true;
  wake();
}

void RpcServer::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(wake_fd_.get(), &one, sizeof(one));
}

void RpcServer::post_completion(Completion completion) {
  {
    std::lock_guard<std::mutex> lock(completions_mutex_);
    completions_.push_back(std::move(completion));
  }
  wake();
}

nlohmann::json RpcServer::reload() {
  if (!reload_hook_) throw RpcError(rpc_code::not_ready, "reload: this daemon has no reload hook");
  std::lock_guard<std::mutex> lock(reload_mutex_);
  try {
    nlohmann::json summary = reload_hook_();
    ++reloads_ok_;
    spdlog::info("reloaded: {}", summary.dump());
    return summary;
  } catch (const std::exception& e) {
    ++reloads_failed_;
    {
      std::lock_guard<std::mutex> err_lock(last_reload_error_mutex_);
      last_reload_error_ = e.what();
    }
    spdlog::error("reload failed, still serving the previous state: {}", e.what());
    throw RpcError(rpc_code::reload_failed, std::string("reload failed, still serving the previous state: ") + e.what());
  }
}

nlohmann::json RpcServer::status() const {
  nlohmann::json j = dispatcher_.stats().to_json();
  j["uptime_s"] = std::chrono::duration<double>(SteadyClock::now() - started_).count();
  j["threads"] = config_.threads;
  j["connections"] = open_connections_.load();
  j["in_flight"] = in_flight_.load();  // as of the I/O thread's last sweep
  j["pid"] = static_cast<long long>(::getpid());
  nlohmann::json reloads{{"ok", reloads_ok_.load()}, {"failed", reloads_failed_.load()}};
  {
    std::lock_guard<std::mutex> lock(last_reload_error_mutex_);
    if (!last_reload_error_.empty()) reloads["last_error"] = last_reload_error_;
  }
  j["reloads"] = std::move(reloads);
  j["connections_evicted"] = evicted_.load();
  j["line_timeouts"] = line_timeouts_.load();
  j["notifications_dropped"] = notifications_dropped_.load();
  return j;
}

void RpcServer::schedule_reload() {
  if (!reload_hook_) {
    spdlog::warn("SIGHUP ignored: this daemon has no reload hook");
    return;
  }
  pool_->submit([this] {
    try {
      reload();
    } catch (const std::exception&) {
      // reload() has logged it and kept the old state.
    }
  });
}

void RpcServer::close_connection(Connection& c, const char* why) {
  if (c.closing) return;
  c.closing = true;
  if (c.in_flight && c.cancel) c.cancel->store(true);
  spdlog::debug("connection {} closed: {}", c.id, why);
}

RpcServer::Connection* RpcServer::eviction_candidate() {
  Connection* best = nullptr;
  SteadyClock::time_point best_since = SteadyClock::time_point::max();
  for (auto& [id, c] : connections_) {
    if (c->closing || !c->waiting_for_client()) continue;
    const SteadyClock::time_point since = c->mid_line() ? c->line_started : c->last_activity;
    if (since < best_since) best_since = since, best = c.get();
  }
  return best;
}

void RpcServer::accept_all(SteadyClock::time_point now) {
  for (;;) {
    UniqueFd fd(::accept4(listener_.fd.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd) {
      if (errno == EINTR) continue;
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
        // The pending connection stays queued; without a pause poll would report it forever.
        spdlog::warn("accept: {}; pausing accepts for 100 ms", std::strerror(errno));
        accept_paused_until_ = now + std::chrono::milliseconds(100);
      }
      return;  // EAGAIN, or a connection that went away before we took it
    }
    std::size_t live = 0;  // closed ones are erased by the next sweep
    for (const auto& [other, c] : connections_) live += c->closing ? 0 : 1;
    if (live >= static_cast<std::size_t>(config_.max_connections)) {
      Connection* victim = eviction_candidate();
      if (victim == nullptr) {
        send_parting_error(fd.get(), rpc_code::server_busy,
                           "server busy: " + std::to_string(config_.max_connections) +
                               " connections open, all with requests; try again later");
        spdlog::warn("refused a connection: {} already open, all busy", config_.max_connections);
        continue;
      }
      send_parting_error(victim->fd.get(), rpc_code::server_busy,
                         "server busy: this connection was closed to serve a new client (it had no complete request)");
      close_connection(*victim, "evicted for a new client");
      ++evicted_;
    }
    const std::uint64_t id = next_connection_id_++;
    connections_.emplace(id, std::make_unique<Connection>(id, std::move(fd), config_.max_message_bytes, now));
    open_connections_ = connections_.size();
    spdlog::debug("connection {} opened", id);
  }
}

void RpcServer::read_some(Connection& c, SteadyClock::time_point now) {
  static thread_local std::vector<char> buffer(read_chunk_bytes);
  static thread_local std::vector<Frame> frames;
  const auto n = ::recv(c.fd.get(), buffer.data(), buffer.size(), 0);
  if (n > 0) {
    frames.clear();
    const bool was_mid_line = c.mid_line();
    c.framer.feed(buffer.data(), static_cast<std::size_t>(n), frames);
    // A line unfinished after this chunk started in it unless it was already under way and no line ended.
    if (c.mid_line() && (!was_mid_line || !frames.empty())) c.line_started = now;
    for (auto& f : frames) c.pending.push_back({std::move(f), now});
    c.last_activity = now;
  } else if (n == 0) {
    c.read_eof = true;
    if (c.framer.buffered() > 0)
      spdlog::debug("connection {}: dropping {} bytes of an unfinished line at end of input", c.id, c.framer.buffered());
  } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
    close_connection(c, std::strerror(errno));
  }
}

void RpcServer::flush(Connection& c, SteadyClock::time_point now) {
  while (c.out_sent < c.out.size()) {
    const auto n = ::send(c.fd.get(), c.out.data() + c.out_sent, c.out.size() - c.out_sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out_sent += static_cast<std::size_t>(n);
      c.last_activity = now;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (c.out_sent >= read_chunk_bytes) {  // notifications keep appending: drop what is sent
        c.out.erase(0, c.out_sent);
        c.out_sent = 0;
      }
      return;
    }
    close_connection(c, n < 0 ? std::strerror(errno) : "send returned 0");
    return;
  }
  c.out_sent = 0;
  if (c.out.capacity() > read_chunk_bytes) {
    std::string().swap(c.out);  // do not keep a big reply's buffer for the connection's lifetime
  } else {
    c.out.clear();
  }
}

void RpcServer::dispatch_next(Connection& c, SteadyClock::time_point now) {
  while (!c.closing && !c.in_flight && c.out.empty() && !c.pending.empty()) {
    Connection::Pending p = std::move(c.pending.front());
    c.pending.pop_front();
    if (p.frame.oversize) {
      spdlog::warn("connection {}: message over {} bytes refused", c.id, config_.max_message_bytes);
      c.out = dispatcher_.oversize_response(config_.max_message_bytes) + "\n";
      flush(c, now);
      continue;
    }
    c.in_flight = true;
    c.cancel = std::make_shared<std::atomic<bool>>(false);
    pool_->submit([this, id = c.id, line = std::move(p.frame.line), received = p.received, cancel = c.cancel] {
      Completion done{id, std::nullopt, true};
      const NotificationSink sink = [this, id](std::string text) { post_completion({id, std::move(text), false}); };
      try {
        done.response = dispatcher_.handle_line(line, received, cancel.get(), sink);
      } catch (const std::exception& e) {  // handle_line turns request errors into replies; this is e.g. bad_alloc
        spdlog::error("connection {}: {}", id, e.what());
        done.response = nlohmann::json{{"jsonrpc", "2.0"},
                                       {"id", nullptr},
                                       {"error", to_json(RpcErrorInfo{rpc_code::internal_error,
                                                                      std::string("internal error: ") + e.what(),
                                                                      nullptr})}}
                            .dump();
      }
      post_completion(std::move(done));
    });
  }
}

void RpcServer::run(const SignalPipe* signals) {
  std::vector<pollfd> fds;
  std::vector<Connection*> polled;
  std::vector<Completion> done;
  std::optional<SteadyClock::time_point> flush_deadline;
  const auto idle = std::chrono::milliseconds(config_.idle_timeout_ms);
  const auto line_limit = std::chrono::milliseconds(config_.line_timeout_ms);

  const auto begin_stop = [&](const char* why) {
    if (stopping_) {
      spdlog::warn("{} again: cancelling the requests in flight", why);
      for (auto& [id, c] : connections_)
        if (c->in_flight && c->cancel) c->cancel->store(true);
      return;
    }
    spdlog::info("{}: no new connections; finishing the requests in flight", why);
    stopping_ = true;
    listener_.fd.reset();  // connect() now fails with ECONNREFUSED; the file goes at the end
    for (auto& [id, c] : connections_) c->pending.clear();
  };

  for (;;) {
    if (stop_requested_.exchange(false)) begin_stop("stop requested");
    auto now = SteadyClock::now();

    // Sweep before polling, so that the effects of the last events (and a stop) are acted on first.
    bool any_in_flight = false;
    std::size_t in_flight = 0;
    for (auto it = connections_.begin(); it != connections_.end();) {
      Connection& c = *it->second;
      if (!c.closing && !stopping_) dispatch_next(c, now);
      if (!c.closing && !c.in_flight) {
        if (c.out.empty() && c.pending.empty() && (c.read_eof || stopping_)) {
          close_connection(c, c.read_eof ? "end of input" : "daemon stopping");
        } else if (now - c.last_activity >= idle) {
          close_connection(c, c.framer.buffered() > 0 ? "idle with an unfinished line" : "idle");
        } else if (c.pending.empty() && c.mid_line() && now - c.line_started >= line_limit) {
          send_parting_error(c.fd.get(), rpc_code::invalid_request,
                             "invalid request: the line was not completed within " +
                                 std::to_string(config_.line_timeout_ms) + " ms; closing the connection");
          ++line_timeouts_;
          close_connection(c, "line not completed within the line timeout");
        }
      }
      any_in_flight = any_in_flight || c.in_flight;
      in_flight += c.in_flight ? 1 : 0;
      if (c.closing) {
        it = connections_.erase(it);
      } else {
        ++it;
      }
    }
    open_connections_ = connections_.size();
    in_flight_ = in_flight;

    if (stopping_ && !any_in_flight) {
      if (!flush_deadline) flush_deadline = now + std::chrono::milliseconds(config_.shutdown_flush_ms);
      if (connections_.empty() || now >= *flush_deadline) break;
    }

    fds.clear();
    polled.clear();
    fds.push_back({wake_fd_.get(), POLLIN, 0});
    const std::size_t signal_index = fds.size();
    if (signals != nullptr) fds.push_back({signals->read_fd(), POLLIN, 0});
    const std::size_t listen_index = fds.size();
    const bool poll_listener = listener_.fd && now >= accept_paused_until_;
    if (poll_listener) fds.push_back({listener_.fd.get(), POLLIN, 0});
    const std::size_t first_connection = fds.size();

    SteadyClock::time_point next_timer = SteadyClock::time_point::max();
    if (listener_.fd && !poll_listener) next_timer = accept_paused_until_;
    for (auto& [id, c] : connections_) {
      short events = 0;
      if (!c->out.empty()) {
        events |= POLLOUT;
      } else if (!c->in_flight && c->pending.empty() && !c->read_eof && !stopping_) {
        events |= POLLIN;
      }
      if (c->in_flight && !c->rdhup_seen) events |= POLLRDHUP;
      fds.push_back({c->fd.get(), events, 0});  // POLLHUP and POLLERR are reported whatever the events
      polled.push_back(c.get());
      if (!c->in_flight) next_timer = std::min(next_timer, c->last_activity + idle);
      if (!c->in_flight && c->pending.empty() && c->mid_line()) next_timer = std::min(next_timer, c->line_started + line_limit);
    }
    if (flush_deadline) next_timer = std::min(next_timer, *flush_deadline);
    const int timeout_ms = next_timer == SteadyClock::time_point::max() ? -1 : ms_until(now, next_timer);

    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    now = SteadyClock::now();

    if (ready > 0 && (fds[0].revents & POLLIN)) {
      std::uint64_t count = 0;
      [[maybe_unused]] const auto n = ::read(wake_fd_.get(), &count, sizeof(count));
    }
    {
      std::lock_guard<std::mutex> lock(completions_mutex_);
      done.swap(completions_);
    }
    for (auto& d : done) {
      const auto it = connections_.find(d.connection);
      if (it == connections_.end()) continue;  // its client left while the request ran
      Connection& c = *it->second;
      if (!d.final) {  // a notification of the request in flight
        if (c.closing || !d.response) continue;
        if (c.out.size() - c.out_sent + d.response->size() + 1 > config_.max_unsent_notification_bytes) {
          ++notifications_dropped_;
          continue;
        }
        c.out += *d.response;
        c.out.push_back('\n');
        flush(c, now);
        continue;
      }
      c.in_flight = false;
      c.cancel.reset();
      c.last_activity = now;
      c.line_started = now;  // a buffered half line could not advance while the request ran
      if (d.response && !c.closing) {
        c.out += *d.response;  // after any notifications still unsent
        c.out.push_back('\n');
        flush(c, now);
      }
    }
    done.clear();

    if (ready > 0 && signals != nullptr && (fds[signal_index].revents & POLLIN)) {
      for (const int sig : signals->drain()) {
        if (sig == SIGTERM) begin_stop("SIGTERM");
        if (sig == SIGINT) begin_stop("SIGINT");
        if (sig == SIGHUP && !stopping_) schedule_reload();
      }
    }
    if (ready > 0 && poll_listener && listener_.fd && (fds[listen_index].revents & POLLIN)) accept_all(now);

    for (std::size_t i = 0; ready > 0 && i < polled.size(); ++i) {
      Connection& c = *polled[i];
      const short re = fds[first_connection + i].revents;
      if (re == 0 || c.closing) continue;
      if (re & (POLLERR | POLLNVAL)) {
        close_connection(c, "socket error");
        continue;
      }
      if (re & POLLHUP) {  // both directions shut: nothing we send can arrive
        close_connection(c, "client hung up");
        continue;
      }
      if (re & POLLOUT) flush(c, now);
      if (re & POLLIN) read_some(c, now);
      if ((re & POLLRDHUP) && !(re & POLLIN)) c.rdhup_seen = true;  // read the rest once the request is done
    }
  }

  connections_.clear();
  open_connections_ = 0;
  pool_->shutdown();  // requests whose clients left still finish here
  remove_socket_file(listener_);
  listener_.path.clear();
  spdlog::info("stopped");
}

}  // namespace lsp::planner
