// ConnectionGate: one thread (hdrcast-gate) that accepts every connection and reads each
// request head into memory under fixed limits before any worker sees it: a head of at most
// head_bytes and `headers` lines, sent within head_time of its first byte, a first byte within
// `idle` of the connection's opening or its last answer. A head over a limit gets 431, a late
// one 408, an idle connection is closed; when `max_waiting` connections wait, the one that has
// waited longest is closed for a new one. So a slow or idle client costs one small buffer and
// never a worker thread, and nothing a connection sends before its head is complete (its
// credentials included) can make the server hold more than head_bytes for it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "base/error.h"

namespace hdrcast {

struct ConnectionLimits {
  size_t head_bytes = 16 * 1024;                // request line and headers, CRLFs included
  size_t line_bytes = 8 * 1024;                 // one line (cpp-httplib's own limit)
  int headers = 100;                            // header lines
  std::chrono::milliseconds head_time{10'000};  // the head, from its first byte; also the body
  std::chrono::milliseconds idle{5'000};        // before a request's first byte
  size_t max_waiting = 4096;                    // connections waiting for a head at once
  // Connections open at once, waiting or being answered: with the head limit, what all of them
  // can make the server hold before authentication (8192 x 16 KiB = 128 MiB at most).
  size_t max_open = 8192;
  int requests_per_connection = 100;  // then the answer says Connection: close
};

// An open connection whose head is complete (or that waits for its next one).
struct Connection {
  int fd = -1;
  std::string buffered;  // bytes read from the socket and not yet served: a head, and more
  std::string remote_ip, local_ip;
  int remote_port = 0, local_port = 0;
  int served = 0;                                   // requests answered on it
  std::chrono::steady_clock::time_point head_done;  // when its head was complete
};

// What the bytes read so far say of a request head.
struct HeadCheck {
  enum Verdict { incomplete, complete, too_large, too_many_headers, line_too_long } verdict;
  size_t start = 0;  // complete: where its request line starts (after empty lines)
  size_t end = 0;    // complete: where it ends, its empty line included
};
// Where a look at a growing head stopped: the next look starts there, so a head that comes a
// byte at a time is scanned once, not once a byte.
struct HeadScan {
  size_t line_start = 0;    // the first line not yet complete
  int lines = 0;            // complete non-empty lines before it
  size_t request_line = 0;  // where the first of them starts
};
// Looks at `bytes` (a connection's, from a request's first byte; only ever appended to since
// `scan` began) under `limits`. A line ends with CRLF or LF alone; empty lines before the
// request line are passed over (RFC 9112 2.2); the head ends with an empty line. Bytes past
// head_bytes + 1 are not looked at (the gate reads no more).
HeadCheck check_head(std::string_view bytes, const ConnectionLimits& limits, HeadScan& scan);

class ConnectionGate {
 public:
  // `serve` takes a connection whose buffer starts with a whole head; it runs on the gate's
  // thread and must only hand the connection on (to a worker queue).
  ConnectionGate(ConnectionLimits limits, std::function<void(Connection)> serve);
  ~ConnectionGate();  // stop()
  ConnectionGate(const ConnectionGate&) = delete;
  ConnectionGate& operator=(const ConnectionGate&) = delete;

  // Takes a bound, listening socket (made non-blocking here) and starts the thread.
  Result<void> start(int listen_fd);
  // A served connection waits for its next request here (keep-alive); closed if stopped.
  void give_back(Connection c);
  // A served connection was closed by its worker: room for another.
  void closed();
  // Closes the listener and every connection waiting here, now; idempotent. stop_fd() stays
  // readable from then on, so a worker that polls it with its socket wakes at once.
  void stop();
  int stop_fd() const { return stop_fd_; }
  bool stopping() const;
  const ConnectionLimits& limits() const { return limits_; }

  struct Figures {
    int64_t accepted = 0, too_large = 0, timed_out = 0, idle_closed = 0, evicted = 0;
    size_t waiting = 0;
  };
  Figures figures() const;

 private:
  struct Waiting;
  void loop();
  void accept_all();
  void add(Connection c);
  void read_from(Waiting& w);
  void look_at_head(Waiting& w);  // dispatches, refuses or leaves it waiting
  void refuse(Waiting& w, int status, const char* reason, const std::string& why);
  void close_waiting(int fd);
  void expire(std::chrono::steady_clock::time_point now);
  void evict_oldest();
  void resume_accepting();

  const ConnectionLimits limits_;
  const std::function<void(Connection)> serve_;
  int listen_fd_ = -1, epoll_fd_ = -1, wake_fd_ = -1, stop_fd_ = -1;
  bool listening_ = true;  // false while accept() fails for want of descriptors, or max_open
  std::atomic<size_t> handed_out_{0};  // connections given to `serve` and not back or closed

  mutable std::mutex mutex_;  // guards incoming_, stopping_ and figures_
  std::vector<Connection> incoming_;
  bool stopping_ = false;
  Figures figures_;

  std::unordered_map<int, std::unique_ptr<Waiting>> waiting_;  // the gate thread's alone
  std::thread thread_;
};

}  // namespace hdrcast
