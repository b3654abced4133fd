#pragma once
// Turns SIGTERM, SIGINT and SIGHUP into bytes on a pipe (the self-pipe trick) so the server's poll
// loop handles them outside signal context; ignores SIGPIPE. One instance per process.

#include <csignal>
#include <vector>

#include "planner/rpc/unique_fd.hpp"

namespace lsp::planner {

class SignalPipe {
 public:
  /// Installs the handlers; throws std::logic_error if another SignalPipe is alive.
  SignalPipe();
  /// Restores the default dispositions.
  ~SignalPipe();
  SignalPipe(const SignalPipe&) = delete;
  SignalPipe& operator=(const SignalPipe&) = delete;

  /// Readable (non-blocking) end: each byte is the number of a signal received.
  int read_fd() const { return read_.get(); }
  /// Reads every pending signal number (empty if none).
  std::vector<int> drain() const;

 private:
  UniqueFd read_;
  UniqueFd write_;
};

}  // namespace lsp::planner
