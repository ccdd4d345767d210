// listen_tcp, listen_unix: getaddrinfo, bind, listen; a Unix path is probed with connect().
#include "http/listen_socket.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hdrcast {

Result<ListenSocket> listen_tcp(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int e = getaddrinfo(host.c_str(), service.c_str(), &hints, &found); e != 0)
    return Error{ErrorCode::io,
                 fmt::format("cannot listen on {}:{}: {}", host, port, gai_strerror(e))};
  std::string why = "no address";
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      why = std::strerror(errno);
      continue;
    }
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (a->ai_family == AF_INET6) setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &yes, sizeof yes);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd, kListenBacklog) != 0) {
      why = std::strerror(errno);
      close(fd);
      continue;
    }
    sockaddr_storage bound{};
    socklen_t len = sizeof bound;
    getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
    const int bound_port = bound.ss_family == AF_INET6
                               ? ntohs(reinterpret_cast<sockaddr_in6&>(bound).sin6_port)
                               : ntohs(reinterpret_cast<sockaddr_in&>(bound).sin_port);
    freeaddrinfo(found);
    return ListenSocket{fd, bound_port};
  }
  freeaddrinfo(found);
  return Error{ErrorCode::io, fmt::format("cannot listen on {}:{}: {}", host, port, why)};
}

Result<ListenSocket> listen_unix(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path)
    return Error{ErrorCode::usage, fmt::format("--unix {}: longer than a socket path may be ({})",
                                               path, sizeof addr.sun_path - 1)};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{ErrorCode::io, fmt::format("--unix {}: {}", path, std::strerror(errno))};
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      close(fd);
      return Error{ErrorCode::io,
                   fmt::format("--unix {}: the file exists and is not a socket", path)};
    }
    // A socket file: live if something accepts on it (then it is not ours to take), stale if
    // the connection is refused (left by a run that ended without removing it).
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool live =
        probe >= 0 && ::connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    if (probe >= 0) close(probe);
    if (live) {
      close(fd);
      return Error{ErrorCode::io,
                   fmt::format("--unix {}: a server is listening there already", path)};
    }
    ::unlink(path.c_str());
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(fd, kListenBacklog) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    return Error{ErrorCode::io, fmt::format("cannot listen on the Unix socket {}: {}", path, why)};
  }
  // As open as a loopback port (any local user may connect): the folder it is in decides who
  // can reach it.
  ::chmod(path.c_str(), 0666);
  return ListenSocket{fd, 0};
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  return host.size() > 10 && host.compare(host.size() - 10, 10, ".localhost") == 0;
}

}  // namespace hdrcast
