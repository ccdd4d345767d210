// ConnectionGate: an epoll loop over the listener and every connection that waits for a head;
// expiries are found by a scan four times a second (a few thousand connections at most).
#include "http/connection_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace hdrcast {

using Clock = std::chrono::steady_clock;

namespace {

constexpr auto kScan = std::chrono::milliseconds(250);
// After a refusal the connection is read (and the bytes dropped) for at most this long, so
// that closing it does not reset it before the client has read the answer.
constexpr auto kLinger = std::chrono::milliseconds(2000);

void address_of(const sockaddr_storage& a, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
    inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text);
    port = ntohs(v4.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
    inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text);
    port = ntohs(v6.sin6_port);
  } else {
    port = 0;  // a Unix socket has no address
  }
  ip = text;
}

}  // namespace

HeadCheck check_head(std::string_view b, const ConnectionLimits& limits, HeadScan& scan) {
  // One byte past the limit says all there is to say (and the gate reads no more): the verdict
  // is then the same however the bytes came.
  b = b.substr(0, limits.head_bytes + 1);
  while (scan.line_start < b.size()) {
    const size_t nl = b.find('\n', scan.line_start);
    const size_t line_end = nl == std::string_view::npos ? b.size() : nl + 1;
    if (line_end - scan.line_start > limits.line_bytes) return {HeadCheck::line_too_long};
    if (line_end > limits.head_bytes) return {HeadCheck::too_large};
    if (nl == std::string_view::npos) break;
    const size_t length = nl - scan.line_start - (nl > scan.line_start && b[nl - 1] == '\r');
    if (length > 0 && scan.lines == 0) scan.request_line = scan.line_start;
    scan.line_start = nl + 1;
    if (length == 0 && scan.lines > 0) return {HeadCheck::complete, scan.request_line, nl + 1};
    if (length > 0 && ++scan.lines - 1 > limits.headers) return {HeadCheck::too_many_headers};
  }
  return {HeadCheck::incomplete};
}

struct ConnectionGate::Waiting {
  Connection c;
  Clock::time_point since;           // opened, or given back
  Clock::time_point first_byte{};    // of the head; zero until it comes
  Clock::time_point linger_until{};  // refused: reading and dropping until then
  HeadScan scan;                     // how far its head has been looked at
};

ConnectionGate::ConnectionGate(ConnectionLimits limits, std::function<void(Connection)> serve)
    : limits_(limits), serve_(std::move(serve)) {
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  stop_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
}

ConnectionGate::~ConnectionGate() {
  stop();
  for (int fd : {epoll_fd_, wake_fd_, stop_fd_})
    if (fd >= 0) close(fd);
}

Result<void> ConnectionGate::start(int listen_fd) {
  if (epoll_fd_ < 0 || wake_fd_ < 0 || stop_fd_ < 0)
    return Error{ErrorCode::io, fmt::format("cannot serve: {}", std::strerror(errno))};
  listen_fd_ = listen_fd;
  fcntl(listen_fd_, F_SETFL, fcntl(listen_fd_, F_GETFL) | O_NONBLOCK);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = wake_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
  ev.data.fd = listen_fd_;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev) != 0)
    return Error{ErrorCode::io, fmt::format("cannot serve: epoll: {}", std::strerror(errno))};
  thread_ = std::thread([this] { loop(); });
  pthread_setname_np(thread_.native_handle(), "hdrcast-gate");
  return {};
}

void ConnectionGate::give_back(Connection c) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      incoming_.push_back(std::move(c));
      c.fd = -1;
    }
  }
  --handed_out_;
  if (c.fd >= 0) {
    close(c.fd);
    return;
  }
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = write(wake_fd_, &one, sizeof one);
}

void ConnectionGate::closed() {
  if (handed_out_.fetch_sub(1) >= limits_.max_open) {  // the gate may be waiting for room
    const uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = write(wake_fd_, &one, sizeof one);
  }
}

void ConnectionGate::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = write(stop_fd_, &one, sizeof one);
  n = write(wake_fd_, &one, sizeof one);
  if (thread_.joinable()) thread_.join();
  for (auto& [fd, w] : waiting_) close(fd);
  waiting_.clear();
  for (Connection& c : incoming_) close(c.fd);
  incoming_.clear();
  if (listen_fd_ >= 0) close(listen_fd_);
  listen_fd_ = -1;
}

bool ConnectionGate::stopping() const {
  std::lock_guard lock(mutex_);
  return stopping_;
}

ConnectionGate::Figures ConnectionGate::figures() const {
  std::lock_guard lock(mutex_);
  return figures_;
}

void ConnectionGate::loop() {
  epoll_event events[128];
  Clock::time_point next_scan = Clock::now() + kScan;
  while (true) {
    const auto wait = std::chrono::ceil<std::chrono::milliseconds>(next_scan - Clock::now());
    const int n = epoll_wait(epoll_fd_, events, 128, int(std::max<int64_t>(0, wait.count())));
    if (n < 0 && errno != EINTR) {
      spdlog::error("connection gate: epoll_wait: {}", std::strerror(errno));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::vector<Connection> incoming;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      incoming.swap(incoming_);
    }
    for (Connection& c : incoming) add(std::move(c));
    if (!listening_ && waiting_.size() + handed_out_ < limits_.max_open) resume_accepting();
    for (int i = 0; i < n; ++i) {
      const int fd = events[i].data.fd;
      if (fd == wake_fd_) {
        uint64_t count;
        [[maybe_unused]] const ssize_t got = read(wake_fd_, &count, sizeof count);
      } else if (fd == listen_fd_) {
        accept_all();
      } else if (auto it = waiting_.find(fd); it != waiting_.end()) {
        read_from(*it->second);
      }
    }
    const Clock::time_point now = Clock::now();
    if (now >= next_scan) {
      expire(now);
      next_scan = now + kScan;
    }
  }
}

void ConnectionGate::accept_all() {
  while (true) {
    // At max_open with none waiting (all are being answered), accepting pauses until one
    // closes (the kernel's backlog holds the newcomers); with some waiting, add() makes room.
    if (waiting_.empty() && handed_out_ >= limits_.max_open) {
      epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
      listening_ = false;
      return;
    }
    sockaddr_storage remote{};
    socklen_t len = sizeof remote;
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&remote), &len,
                           SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno == EMFILE || errno == ENFILE) {
        // Out of descriptors: make room with the connection that waited longest, or else stop
        // accepting until the next scan (the backlog keeps the newcomers).
        if (!waiting_.empty()) {
          evict_oldest();
          continue;
        }
        epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
        listening_ = false;
        spdlog::warn("connection gate: out of file descriptors; accepting again shortly");
      }
      return;  // EAGAIN: all taken
    }
    if (remote.ss_family == AF_INET || remote.ss_family == AF_INET6) {
      // An answer goes out in two writes (head, body): without this, the second waits for the
      // client's delayed acknowledgement of the first, 40 ms a request on a kept connection.
      const int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    }
    Connection c;
    c.fd = fd;
    address_of(remote, c.remote_ip, c.remote_port);
    sockaddr_storage local{};
    len = sizeof local;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0)
      address_of(local, c.local_ip, c.local_port);
    {
      std::lock_guard lock(mutex_);
      ++figures_.accepted;
    }
    add(std::move(c));
  }
}

void ConnectionGate::add(Connection c) {
  while (!waiting_.empty() && (waiting_.size() >= limits_.max_waiting ||
                               waiting_.size() + handed_out_ >= limits_.max_open))
    evict_oldest();
  auto w = std::make_unique<Waiting>();
  w->since = Clock::now();
  w->c = std::move(c);
  const int fd = w->c.fd;
  epoll_event ev{};
  ev.events = EPOLLIN | EPOLLRDHUP;
  ev.data.fd = fd;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
    close(fd);
    return;
  }
  Waiting& ref = *w;
  waiting_[fd] = std::move(w);
  {
    std::lock_guard lock(mutex_);
    figures_.waiting = waiting_.size();
  }
  if (!ref.c.buffered.empty()) {  // pipelined: the next head may be here already
    ref.first_byte = ref.since;
    look_at_head(ref);
  }
}

void ConnectionGate::read_from(Waiting& w) {
  const int fd = w.c.fd;
  char chunk[4096];
  while (true) {
    const bool lingering = w.linger_until != Clock::time_point{};
    // Never more than one byte past the limit: that byte says the head is too large.
    const size_t room =
        lingering ? sizeof chunk
                  : std::min(sizeof chunk, limits_.head_bytes + 1 -
                                               std::min(w.c.buffered.size(), limits_.head_bytes));
    const ssize_t got = recv(fd, chunk, room, MSG_DONTWAIT);
    if (got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      close_waiting(fd);  // the client went
      return;
    }
    if (got < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (lingering) continue;  // dropped
    if (w.first_byte == Clock::time_point{}) w.first_byte = Clock::now();
    w.c.buffered.append(chunk, size_t(got));
    look_at_head(w);
    if (waiting_.find(fd) == waiting_.end()) return;  // handed on
  }
}

void ConnectionGate::look_at_head(Waiting& w) {
  const HeadCheck head = check_head(w.c.buffered, limits_, w.scan);
  switch (head.verdict) {
    case HeadCheck::incomplete:
      return;
    case HeadCheck::too_large:
      return refuse(w, 431, "Request Header Fields Too Large",
                    fmt::format("the request head is over {} bytes", limits_.head_bytes));
    case HeadCheck::line_too_long:
      return refuse(w, 431, "Request Header Fields Too Large",
                    fmt::format("a line of the request head is over {} bytes", limits_.line_bytes));
    case HeadCheck::too_many_headers:
      return refuse(w, 431, "Request Header Fields Too Large",
                    fmt::format("the request has over {} header lines", limits_.headers));
    case HeadCheck::complete:
      break;
  }
  const int fd = w.c.fd;
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  Connection c = std::move(w.c);
  c.buffered.erase(0, head.start);  // empty lines before the request line
  c.head_done = Clock::now();
  waiting_.erase(fd);
  {
    std::lock_guard lock(mutex_);
    figures_.waiting = waiting_.size();
  }
  ++handed_out_;
  serve_(std::move(c));
}

// Answers with `status` and closes after a linger (the rest of what the client sends is
// dropped, never kept).
void ConnectionGate::refuse(Waiting& w, int status, const char* reason, const std::string& why) {
  const std::string body = fmt::format("{{\"error\":\"{}\"}}", why);
  const std::string answer = fmt::format(
      "HTTP/1.1 {} {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n"
      "Connection: close\r\n\r\n{}",
      status, reason, body.size(), body);
  [[maybe_unused]] const ssize_t sent =
      send(w.c.fd, answer.data(), answer.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  shutdown(w.c.fd, SHUT_WR);
  w.c.buffered.clear();
  w.c.buffered.shrink_to_fit();
  w.linger_until = Clock::now() + kLinger;
  std::lock_guard lock(mutex_);
  if (status == 408)
    ++figures_.timed_out;
  else
    ++figures_.too_large;
}

void ConnectionGate::close_waiting(int fd) {
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  close(fd);
  waiting_.erase(fd);
  std::lock_guard lock(mutex_);
  figures_.waiting = waiting_.size();
}

void ConnectionGate::expire(Clock::time_point now) {
  std::vector<int> closing;
  std::vector<Waiting*> late;
  for (auto& [fd, w] : waiting_) {
    if (w->linger_until != Clock::time_point{}) {
      if (now >= w->linger_until) closing.push_back(fd);
    } else if (w->first_byte == Clock::time_point{}) {
      if (now - w->since >= limits_.idle) closing.push_back(fd);
    } else if (now - w->first_byte >= limits_.head_time) {
      late.push_back(w.get());
    }
  }
  for (Waiting* w : late)
    refuse(*w, 408, "Request Timeout",
           fmt::format("the request head took over {} s", limits_.head_time.count() / 1000.0));
  {
    std::lock_guard lock(mutex_);
    for (int fd : closing)
      if (waiting_[fd]->linger_until == Clock::time_point{}) ++figures_.idle_closed;
  }
  for (int fd : closing) close_waiting(fd);
  if (!listening_) resume_accepting();
}

void ConnectionGate::resume_accepting() {
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = listen_fd_;
  listening_ = epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev) == 0;
}

void ConnectionGate::evict_oldest() {
  auto oldest = std::min_element(
      waiting_.begin(), waiting_.end(),
      [](const auto& a, const auto& b) { return a.second->since < b.second->since; });
  if (oldest == waiting_.end()) return;
  {
    std::lock_guard lock(mutex_);
    ++figures_.evicted;
  }
  close_waiting(oldest->first);
}

}  // namespace hdrcast
