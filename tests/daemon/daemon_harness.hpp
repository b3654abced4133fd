#pragma once
// Test harness for the daemon: a temporary directory, a child process (the real lsp-plannerd or
// lsp-plan) with bounded waits, and a raw socket connection that can send anything.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/rpc/unique_fd.hpp"

namespace lsp::planner::test {

/// mkdtemp under /tmp (short, so socket paths fit sockaddr_un); removed recursively on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// A child process; killed (SIGKILL) and reaped on destruction if still running.
class Child {
 public:
  /// Starts argv[0] with stdin from `stdin_file` (or /dev/null) and stdout/stderr to the given files.
  Child(const std::vector<std::string>& argv, const std::string& stdout_file, const std::string& stderr_file,
        const std::string& stdin_file = "/dev/null");
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  /// Waits up to `timeout` for the exit; the exit code, or -signal if killed, or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  void signal(int signo) const;

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// lsp-plannerd on `socket`, with the given store and domains dirs and extra flags; start() waits (up
/// to 10 s) until it accepts connections.
class Daemon {
 public:
  Daemon(const TempDir& dir, const std::string& socket, std::vector<std::string> extra_flags = {},
         const std::string& store = "", const std::string& domains = "");
  /// Starts the process without waiting.
  void launch();
  /// launch(), then wait until the socket accepts; false if the process exited (or never listened)
  /// within 10 s.
  bool start();
  Child& process() { return *child_; }
  const std::string& socket() const { return socket_; }
  std::string log() const;

 private:
  std::vector<std::string> argv_;
  std::string socket_;
  std::string log_file_;
  std::optional<Child> child_;
};

/// A raw client connection with bounded waits.
class Connection {
 public:
  explicit Connection(const std::string& socket);  ///< throws if it cannot connect
  void send(const std::string& bytes);              ///< all of it, blocking
  /// The next line, or nullopt if the daemon closed the connection or nothing came within `timeout`.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));
  /// The next line parsed as JSON (null JSON if none came).
  nlohmann::json read_json(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));
  /// Sends request + "\n" and returns the next line as JSON.
  nlohmann::json roundtrip(const nlohmann::json& request);
  /// True if the daemon closes the connection within `timeout` (bytes it sends meanwhile are dropped).
  bool closed_by_peer_within(std::chrono::milliseconds timeout);
  void close() { fd_.reset(); }

 private:
  UniqueFd fd_;
  std::string buffer_;
};

/// {"jsonrpc": "2.0", "id": id, "method": method, "params": params}.
nlohmann::json request(int id, const std::string& method, const nlohmann::json& params = nlohmann::json::object());

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);

}  // namespace lsp::planner::test
