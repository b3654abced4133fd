#include "planner/daemon/service_manager.hpp"

#include <time.h>

#include <cstdlib>
#include <stdexcept>

#include <spdlog/spdlog.h>

#if LSP_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace lsp::planner {

bool have_service_manager_support() { return LSP_HAVE_SYSTEMD != 0; }

int inherited_listen_fd() {
#if LSP_HAVE_SYSTEMD
  const int n = sd_listen_fds(1);
  if (n < 0) throw std::runtime_error("socket activation: sd_listen_fds failed: error " + std::to_string(-n));
  if (n == 0) return -1;
  if (n > 1) throw std::runtime_error("socket activation: " + std::to_string(n) + " sockets were passed; lsp-plannerd serves exactly one");
  return SD_LISTEN_FDS_START;
#else
  if (std::getenv("LISTEN_FDS") != nullptr)
    throw std::runtime_error("socket activation: LISTEN_FDS is set but lsp-plannerd was built without libsystemd; install libsystemd-dev "
                             "and rebuild, or give --socket without socket activation");
  return -1;
#endif
}

void notify_service_manager(const std::string& state) {
#if LSP_HAVE_SYSTEMD
  std::string message = state;
  if (state == "RELOADING=1") {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    message += "\nMONOTONIC_USEC=" + std::to_string(static_cast<long long>(ts.tv_sec) * 1000000LL + ts.tv_nsec / 1000);
  }
  const int rc = sd_notify(0, message.c_str());
  if (rc < 0) spdlog::warn("sd_notify({}) failed: error {}", state, -rc);
#else
  (void)state;
#endif
}

}  // namespace lsp::planner
