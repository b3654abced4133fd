#pragma once
// Unix stream sockets: the daemon's listening socket (mode 0600, stale file replaced, a live daemon
// refused) and the client's connection.

#include <sys/types.h>

#include <stdexcept>
#include <string>

#include "planner/rpc/unique_fd.hpp"

namespace lsp::planner {

/// Another process is already serving on the socket path.
class SocketInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// connect() failed: no daemon listening, no such path, or permission denied.
class ConnectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The listening socket and the identity of the file it created, so that shutdown removes that file
/// only, never one a newer daemon has put at the same path.
struct ListeningSocket {
  UniqueFd fd;  ///< non-blocking, close-on-exec
  std::string path;
  dev_t device = 0;
  ino_t inode = 0;
  /// The file is ours to remove at shutdown (false for a socket handed over by systemd, which owns it).
  bool owned = true;
};

/// Binds and listens on `path` with mode 0600. If a socket file exists there: a daemon that accepts a
/// connection makes this throw SocketInUse; a refused connection (ECONNREFUSED: its daemon died)
/// marks it stale and it is replaced. A non-socket file at `path` is never removed (throws
/// std::runtime_error). The mode comes from a umask of 0177 set around bind(), so the file never
/// exists with wider permissions; umask is process-wide, so call this before starting threads that
/// create files. Throws std::invalid_argument if the path does not fit sockaddr_un.
ListeningSocket listen_unix(const std::string& path, int backlog = 128);

/// Serves an already listening socket (socket activation): checks that `fd` is a listening AF_UNIX
/// stream socket, makes it non-blocking and close-on-exec, and takes ownership of it; the file at its
/// address is never removed. Throws std::runtime_error saying what `fd` is instead.
ListeningSocket adopt_listening_socket(int fd);

/// Removes the socket file if it is still the one `socket` created.
void remove_socket_file(const ListeningSocket& socket);

/// A blocking connection to the socket at `path`; throws ConnectError naming the path and the reason.
UniqueFd connect_unix(const std::string& path);

}  // namespace lsp::planner
