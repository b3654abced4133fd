#include "planner/rpc/signal_pipe.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lsp::planner {

namespace {

// The handler may only touch this and call write(2): both are async-signal-safe.
volatile std::sig_atomic_t g_write_fd = -1;
std::atomic<bool> g_installed{false};
constexpr int handled_signals[] = {SIGTERM, SIGINT, SIGHUP};

extern "C" void on_signal(int signo) {
  const int saved = errno;
  const auto byte = static_cast<unsigned char>(signo);
  if (g_write_fd >= 0) {
    // A full pipe drops the byte: fine, the loop already has this kind of signal pending.
    [[maybe_unused]] const auto n = ::write(g_write_fd, &byte, 1);
  }
  errno = saved;
}

}  // namespace

SignalPipe::SignalPipe() {
  if (g_installed.exchange(true)) throw std::logic_error("SignalPipe: only one instance per process");
  int fds[2];
  if (::pipe2(fds, O_NONBLOCK | O_CLOEXEC) != 0) {
    g_installed = false;
    throw std::runtime_error(std::string("pipe2: ") + std::strerror(errno));
  }
  read_.reset(fds[0]);
  write_.reset(fds[1]);
  g_write_fd = fds[1];

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : handled_signals) ::sigaction(sig, &sa, nullptr);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGPIPE, &ignore, nullptr);
}

SignalPipe::~SignalPipe() {
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  for (int sig : handled_signals) ::sigaction(sig, &dfl, nullptr);
  g_write_fd = -1;
  g_installed = false;
}

std::vector<int> SignalPipe::drain() const {
  std::vector<int> signals;
  unsigned char buf[64];
  for (;;) {
    const auto n = ::read(read_.get(), buf, sizeof(buf));
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; ++i) signals.push_back(buf[i]);
  }
  return signals;
}

}  // namespace lsp::planner
