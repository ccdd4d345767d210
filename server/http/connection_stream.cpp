// ConnectionStream: poll() on the socket and the stop descriptor, recv/send without blocking.
#include "http/connection_stream.h"

#include <poll.h>
#include <sys/select.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace hdrcast {

using Clock = std::chrono::steady_clock;

ConnectionStream::ConnectionStream(Connection& c, int stop_fd, std::chrono::milliseconds read_time,
                                   WriteLimits writes)
    : c_(c), stop_fd_(stop_fd), writes_(writes), read_deadline_(c.head_done + read_time) {}

bool ConnectionStream::wait_for(short events, Clock::time_point deadline) const {
  while (true) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd fds[2] = {{c_.fd, events, 0}, {stop_fd_, POLLIN, 0}};
    const int n = poll(fds, 2, int(std::min<int64_t>(left.count(), 1000)));
    if (n < 0 && errno != EINTR) return false;
    if (n <= 0) continue;
    if (fds[1].revents) return false;  // the server stops
    if (fds[0].revents & (events | POLLERR | POLLHUP)) return true;
  }
}

bool ConnectionStream::is_readable() const {
  return offset_ < c_.buffered.size() || wait_for(POLLIN, read_deadline_);
}

bool ConnectionStream::is_writable() const {
  const Clock::time_point now = Clock::now();
  Clock::time_point deadline = now + writes_.write_progress;
  if (write_deadline_ != Clock::time_point{}) deadline = std::min(deadline, write_deadline_);
  return wait_for(POLLOUT, deadline);
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (offset_ < c_.buffered.size()) {
    const size_t n = std::min(size, c_.buffered.size() - offset_);
    std::memcpy(ptr, c_.buffered.data() + offset_, n);
    offset_ += n;
    return ssize_t(n);
  }
  while (true) {
    const ssize_t got = recv(c_.fd, ptr, size, MSG_DONTWAIT);
    if (got >= 0) return got;
    if (errno == EINTR) continue;
    if ((errno != EAGAIN && errno != EWOULDBLOCK) || !wait_for(POLLIN, read_deadline_)) {
      failed_ = true;
      return -1;
    }
  }
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  const Clock::time_point now = Clock::now();
  if (write_deadline_ == Clock::time_point{}) write_deadline_ = now + writes_.write_total;
  size_t sent = 0;
  while (sent < size) {
    const ssize_t n = send(c_.fd, ptr + sent, size - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      sent += size_t(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if ((n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) || !is_writable()) {
      failed_ = true;
      return sent > 0 ? ssize_t(sent) : -1;
    }
  }
  return ssize_t(sent);
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = c_.remote_ip;
  port = c_.remote_port;
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = c_.local_ip;
  port = c_.local_port;
}

socket_t ConnectionStream::socket() const {
  return c_.fd < FD_SETSIZE ? c_.fd : -1;
}

void ConnectionStream::keep_unread() {
  c_.buffered.erase(0, offset_);
  offset_ = 0;
}

}  // namespace hdrcast
