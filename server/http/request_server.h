// RequestServer: cpp-httplib's router and response writer, driven one request at a time on a
// stream the caller owns (the ConnectionGate's connections), instead of its own listener.
#pragma once

#include <httplib.h>

#include <functional>

namespace hdrcast {

class RequestServer : public httplib::Server {
 public:
  // Reads one request from `stream`, routes it and writes the answer (with Connection: close
  // when `last`). False when the stream ended or a write failed; `closed` when the request
  // asked for the connection to close. `setup` sees the parsed request before it is routed.
  bool serve(httplib::Stream& stream, bool last, bool& closed,
             const std::function<void(httplib::Request&)>& setup = {}) {
    return process_request(stream, last, closed, setup);
  }
  // cpp-httplib takes a server without a listening socket of its own for one shutting down
  // (and ends every response body at once): `descriptor` is one for it to see and never use
  // (the gate's stop descriptor) while the service runs, -1 once it stops.
  void set_running(int descriptor) { svr_sock_ = descriptor; }
};

}  // namespace hdrcast
