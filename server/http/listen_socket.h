// The listening sockets of `serve`: TCP on a host and port, or a Unix socket whose path is
// taken only when nothing listens there (a stale socket file is replaced, a live one refused).
#pragma once

#include <string>

#include "base/error.h"

namespace hdrcast {

struct ListenSocket {
  int fd = -1;
  int port = 0;  // the bound port (the chosen one for port 0); 0 on a Unix socket
};

// Backlog of every listener: a burst of connections waits in the kernel, not a second per SYN.
constexpr int kListenBacklog = 1024;

Result<ListenSocket> listen_tcp(const std::string& host, int port);
Result<ListenSocket> listen_unix(const std::string& path);

// Whether `host` (a name or address, as --host takes it) is a loopback one.
bool is_loopback_host(const std::string& host);

}  // namespace hdrcast
