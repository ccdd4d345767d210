// find_connection_socket: a walk over /proc/self/fd, comparing each socket's two addresses.
#include "http/connection_socket.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>

namespace hdrcast {
namespace {

// The numeric address and the port of a socket address; false for families other than IP.
bool ip_and_port(const sockaddr_storage& a, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (a.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
    if (!inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text)) return false;
    port = ntohs(v4.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
    if (!inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text)) return false;
    port = ntohs(v6.sin6_port);
  } else {
    return false;
  }
  ip = text;
  return true;
}

}  // namespace

int find_connection_socket(const std::string& peer_ip, int peer_port, int local_port) {
  if (peer_port <= 0 || local_port <= 0) return -1;
  const std::string wanted_ip = peer_ip.substr(0, peer_ip.find('%'));  // without an IPv6 zone
  // open() then fdopendir(), not opendir(): ThreadSanitizer sees open() make the descriptor,
  // so the reuse of a number another thread just closed (a stream's socket) is no race to it.
  const int dir_fd = ::open("/proc/self/fd", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) return -1;
  DIR* dir = fdopendir(dir_fd);
  if (!dir) {
    ::close(dir_fd);
    return -1;
  }
  int found = -1;
  while (const dirent* entry = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(entry->d_name, &end, 10);
    if (end == entry->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    sockaddr_storage peer{}, own{};
    socklen_t peer_size = sizeof peer, own_size = sizeof own;
    if (getpeername(int(fd), reinterpret_cast<sockaddr*>(&peer), &peer_size) != 0)
      continue;  // not a connected socket
    if (getsockname(int(fd), reinterpret_cast<sockaddr*>(&own), &own_size) != 0) continue;
    std::string ip, own_ip;
    int port = 0, own_port = 0;
    if (!ip_and_port(peer, ip, port) || !ip_and_port(own, own_ip, own_port)) continue;
    if (port == peer_port && own_port == local_port && ip == wanted_ip) {
      found = int(fd);
      break;
    }
  }
  closedir(dir);
  return found;
}

}  // namespace hdrcast
