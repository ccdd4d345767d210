// Finds the socket of an accepted connection from its two addresses. cpp-httplib 0.11's
// DataSink does not expose the socket it writes to, and the stream sender needs it.
#pragma once

#include <string>

namespace hdrcast {

// The open socket of this process whose peer is peer_ip:peer_port and whose own port is
// local_port (as cpp-httplib's Request gives them), or -1 when there is none.
int find_connection_socket(const std::string& peer_ip, int peer_port, int local_port);

}  // namespace hdrcast
