// ConnectionStream: cpp-httplib's Stream over one connection the gate handed on. Reads come
// first from the bytes the gate already read, then from the socket; every wait polls the socket
// with the gate's stop descriptor, so a stopping server wakes each worker at once. A request
// (head and body) must be read within the gate's head_time of its head; each write must make
// progress within write_progress, and a response end within write_total.
#pragma once

#include <httplib.h>

#include <chrono>
#include <string>

#include "http/connection_gate.h"

namespace hdrcast {

struct WriteLimits {
  std::chrono::milliseconds write_progress{5'000};
  std::chrono::milliseconds write_total{60'000};
};

class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(Connection& c, int stop_fd, std::chrono::milliseconds read_time,
                   WriteLimits writes);

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  // The socket, for cpp-httplib's one use of it (a check against select()'s FD_SETSIZE, which
  // this stream never calls: it polls); -1 for a descriptor past that limit.
  socket_t socket() const override;

  // What was read past the request (a pipelined next head): moved back into the connection.
  void keep_unread();
  bool failed() const { return failed_; }  // a read or write timed out, failed or was stopped

 private:
  // Waits until the socket is ready for `events` or `deadline`; false if it is not (or stop).
  bool wait_for(short events, std::chrono::steady_clock::time_point deadline) const;

  Connection& c_;
  const int stop_fd_;
  const WriteLimits writes_;
  size_t offset_ = 0;  // into c_.buffered
  std::chrono::steady_clock::time_point read_deadline_;
  std::chrono::steady_clock::time_point write_deadline_{};  // set by the first write
  bool failed_ = false;
};

}  // namespace hdrcast
