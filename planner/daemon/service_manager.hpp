#pragma once
// What systemd (or any service manager speaking its protocol) hands the daemon and wants to hear:
// a listening socket by socket activation (sd_listen_fds) and readiness/reload notifications
// (sd_notify). Built with libsystemd when pkg-config finds it; without it, activation is refused with a
// clear message and notifications are not sent.

#include <string>

namespace lsp::planner {

/// Whether this build can use socket activation and notifications.
bool have_service_manager_support();

/// The listening socket passed by the service manager (LISTEN_FDS/LISTEN_PID for this process), or -1
/// when none was. Clears the variables so children do not inherit them. Throws std::runtime_error when
/// more than one socket was passed, or sockets were passed to a build without libsystemd.
int inherited_listen_fd();

/// Sends `state` ("READY=1", "RELOADING=1", "STOPPING=1", "STATUS=...") to $NOTIFY_SOCKET if set;
/// RELOADING=1 gets the MONOTONIC_USEC the protocol asks for. A no-op without libsystemd or a manager.
void notify_service_manager(const std::string& state);

}  // namespace lsp::planner
