#include "planner/rpc/unix_socket.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

namespace lsp::planner {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

sockaddr_un make_address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty()) throw std::invalid_argument("socket path must not be empty");
  if (path.size() >= sizeof(addr.sun_path))
    throw std::invalid_argument("socket path '" + path + "' is " + std::to_string(path.size()) +
                                " bytes; the limit is " + std::to_string(sizeof(addr.sun_path) - 1));
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

// 0 on success, else errno of connect().
int try_connect(const sockaddr_un& addr, UniqueFd& out) {
  UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd) return errno;
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) return errno;
  out = std::move(fd);
  return 0;
}

}  // namespace

ListeningSocket listen_unix(const std::string& path, int backlog) {
  const sockaddr_un addr = make_address(path);

  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode))
      throw std::runtime_error("socket path '" + path + "' exists and is not a socket; refusing to replace it");
    UniqueFd probe;
    const int err = try_connect(addr, probe);
    if (err == 0)
      throw SocketInUse("another daemon is already listening on '" + path + "'; stop it or choose another --socket");
    if (err != ECONNREFUSED)
      throw std::runtime_error("cannot tell whether the socket '" + path + "' is in use: connect: " + errno_text(err));
    spdlog::warn("replacing stale socket '{}' (its daemon is gone)", path);
    if (::unlink(path.c_str()) != 0 && errno != ENOENT)
      throw std::runtime_error("cannot remove stale socket '" + path + "': " + errno_text(errno));
  } else if (errno != ENOENT) {
    throw std::runtime_error("cannot stat socket path '" + path + "': " + errno_text(errno));
  }

  ListeningSocket ls;
  ls.path = path;
  ls.fd.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!ls.fd) throw std::runtime_error(std::string("socket(AF_UNIX): ") + errno_text(errno));

  const mode_t old_mask = ::umask(0177);
  const int bind_rc = ::bind(ls.fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  const int bind_errno = errno;
  ::umask(old_mask);
  if (bind_rc != 0) {
    if (bind_errno == EADDRINUSE)
      throw SocketInUse("socket path '" + path + "' was taken by another process while starting");
    throw std::runtime_error("cannot bind socket '" + path + "': " + errno_text(bind_errno));
  }
  // Belt and braces: the umask already gave 0600; chmod makes it explicit and the check proves it.
  if (::chmod(path.c_str(), 0600) != 0 || ::lstat(path.c_str(), &st) != 0 || (st.st_mode & 0777) != 0600) {
    const int err = errno;
    ::unlink(path.c_str());
    throw std::runtime_error("cannot make socket '" + path + "' mode 0600: " + errno_text(err));
  }
  ls.device = st.st_dev;
  ls.inode = st.st_ino;
  if (::listen(ls.fd.get(), backlog) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    throw std::runtime_error("cannot listen on socket '" + path + "': " + errno_text(err));
  }
  return ls;
}

ListeningSocket adopt_listening_socket(int fd) {
  ListeningSocket ls;
  ls.fd.reset(fd);
  ls.owned = false;
  int value = 0;
  socklen_t len = sizeof(value);
  const auto option = [&](int name) {
    len = sizeof(value);
    if (::getsockopt(fd, SOL_SOCKET, name, &value, &len) != 0)
      throw std::runtime_error("inherited descriptor " + std::to_string(fd) + " is not a socket: " + errno_text(errno));
    return value;
  };
  if (option(SO_DOMAIN) != AF_UNIX || option(SO_TYPE) != SOCK_STREAM || option(SO_ACCEPTCONN) == 0)
    throw std::runtime_error("inherited descriptor " + std::to_string(fd) + " is not a listening Unix stream socket");
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0 || ::fcntl(fd, F_SETFD, FD_CLOEXEC) != 0)
    throw std::runtime_error("cannot make inherited socket " + std::to_string(fd) + " non-blocking: " + errno_text(errno));
  sockaddr_un addr{};
  socklen_t alen = sizeof(addr);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &alen) == 0 && alen > sizeof(sa_family_t) && addr.sun_path[0] != '\0')
    ls.path.assign(addr.sun_path, ::strnlen(addr.sun_path, sizeof(addr.sun_path)));
  return ls;
}

void remove_socket_file(const ListeningSocket& socket) {
  if (socket.path.empty() || !socket.owned) return;
  struct stat st {};
  if (::lstat(socket.path.c_str(), &st) != 0) return;
  if (st.st_dev != socket.device || st.st_ino != socket.inode) {
    spdlog::warn("socket '{}' now belongs to another process; leaving it in place", socket.path);
    return;
  }
  if (::unlink(socket.path.c_str()) != 0)
    spdlog::warn("cannot remove socket '{}': {}", socket.path, errno_text(errno));
}

UniqueFd connect_unix(const std::string& path) {
  sockaddr_un addr{};
  try {
    addr = make_address(path);
  } catch (const std::invalid_argument& e) {
    throw ConnectError(e.what());
  }
  UniqueFd fd;
  const int err = try_connect(addr, fd);
  if (err != 0) throw ConnectError("cannot connect to '" + path + "': " + errno_text(err));
  return fd;
}

}  // namespace lsp::planner
