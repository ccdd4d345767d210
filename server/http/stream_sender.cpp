// StreamSender: an epoll loop over the streams' sockets, sending with MSG_DONTWAIT so the
// sockets themselves stay as cpp-httplib set them; woken by an eventfd the hub signals.
#include "http/stream_sender.h"

#include <linux/sockios.h>
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <future>

namespace hdrcast {

using Clock = std::chrono::steady_clock;

namespace {

Clock::time_point next_due(Clock::time_point due, Clock::time_point now, Clock::duration interval) {
  if (interval <= Clock::duration::zero()) return now;
  // On schedule (late by less than an interval): the next is due one interval after this one
  // was, so wake-up delays do not add up and the rate is the one asked for. Later than that
  // (no new frame for a while): one interval from now, never a burst.
  return due + interval >= now ? due + interval : now + interval;
}

}  // namespace

// A stream handed over by run_stream, and the promise its caller waits on.
struct StreamSender::Pending {
  int fd = -1;
  FrameHub* hub = nullptr;
  StreamParts* parts = nullptr;
  StreamLimits limits;
  std::promise<void> done;
};

struct StreamSender::Stream {
  std::shared_ptr<Pending> pending;         // its socket, and its caller's promise
  size_t opening_left = 0;                  // bytes of the opening boundary not yet sent
  std::shared_ptr<const std::string> part;  // the part being sent; null when idle
  size_t offset = 0;                        // bytes of `part` sent
  int64_t seen = 0;                         // EncodedFrame::sequence of the last part started
  Clock::time_point last_start, last_progress;
  Clock::time_point due{};  // with a min_interval: no new part before this
  // Bytes the client has taken (sent less what its socket still queues: over TCP what it
  // acknowledged, over a Unix socket what it read), and when that last grew. A client that
  // reads nothing takes nothing once its receive buffer is full, while our send buffer, which
  // the kernel grows to megabytes, would go on taking parts for half a minute.
  uint64_t sent = 0, taken = 0;
  Clock::time_point took;
  bool gone = false;
};

namespace {

// Bytes in the socket's send queue not yet taken by the peer (TCP: not acknowledged; Unix:
// not read); -1 where the kernel cannot say.
int send_queue_bytes(int fd) {
  int queued = 0;
  return ioctl(fd, SIOCOUTQ, &queued) == 0 ? queued : -1;
}

}  // namespace

StreamSender::StreamSender(StreamSenderOptions options) : options_(options) {
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.ptr = nullptr;  // the wake eventfd; streams carry their Stream
  if (epoll_fd_ < 0 || wake_fd_ < 0 || epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev) != 0) {
    // There is no other stream path: every stream then ends after its headers.
    spdlog::error("stream sender unavailable ({}): no stream can be sent", std::strerror(errno));
    stopping_ = true;  // run_stream refuses
    return;
  }
  thread_ = std::thread([this] { loop(); });
  pthread_setname_np(thread_.native_handle(), "hdrcast-send");
}

StreamSender::~StreamSender() {
  stop();
  if (wake_fd_ >= 0) close(wake_fd_);
  if (epoll_fd_ >= 0) close(epoll_fd_);
}

void StreamSender::watch(FrameHub& hub) {
  std::lock_guard lock(mutex_);
  if (stopping_ || watched_.contains(&hub)) return;
  watched_.emplace(&hub, std::make_unique<StreamParts>(options_.boundary));
  hub.set_listener([this] { wake(); });
}

bool StreamSender::run_stream(int fd, FrameHub& hub, StreamLimits limits) {
  auto pending = std::make_shared<Pending>();
  pending->fd = fd;
  pending->hub = &hub;
  pending->limits = limits;
  std::future<void> done = pending->done.get_future();
  {
    std::lock_guard lock(mutex_);
    const auto parts = watched_.find(&hub);
    if (stopping_ || parts == watched_.end()) return false;
    pending->parts = parts->second.get();
    incoming_.push_back(pending);
    ++count_;
  }
  wake();
  done.wait();
  return true;
}

void StreamSender::stop() {
  std::vector<FrameHub*> watched;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (const auto& w : watched_) watched.push_back(w.first);
  }
  for (FrameHub* hub : watched) hub->set_listener({});
  if (thread_.joinable()) {
    wake();
    thread_.join();
  }
  // The parts stay (a late run_stream may still look one up) until the sender goes.
}

int StreamSender::streams() const {
  std::lock_guard lock(mutex_);
  return count_;
}

void StreamSender::wake() const {
  const uint64_t one = 1;
  // A full counter (never, at 2^64 - 2) would still leave the fd readable: nothing is lost.
  [[maybe_unused]] const ssize_t written = ::write(wake_fd_, &one, sizeof one);
}

void StreamSender::adopt_new_streams() {
  std::vector<std::shared_ptr<Pending>> incoming;
  {
    std::lock_guard lock(mutex_);
    incoming.swap(incoming_);
  }
  const Clock::time_point now = Clock::now();
  for (auto& pending : incoming) {
    auto s = std::make_unique<Stream>();
    s->pending = pending;
    s->opening_left = pending->parts->opening().size();
    s->last_start = s->last_progress = s->took = now;
    epoll_event ev{};
    ev.events = EPOLLOUT | EPOLLET;  // EPOLLERR and EPOLLHUP come regardless
    ev.data.ptr = s.get();
    if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, pending->fd, &ev) != 0) {
      spdlog::warn("stream on socket {} not sent: epoll_ctl: {}", pending->fd,
                   std::strerror(errno));
      s->gone = true;
    }
    flush(*s, now);  // the opening boundary; the scan after adoption starts the first part
    streams_.push_back(std::move(s));
  }
}

void StreamSender::start_part(Stream& s, const std::shared_ptr<const EncodedFrame>& frame,
                              Clock::time_point now) {
  s.part = s.pending->parts->part_for(*frame);
  s.offset = 0;
  s.seen = frame->sequence;
  s.last_start = s.last_progress = now;
  s.due = next_due(s.due, now, s.pending->limits.min_interval);
  flush(s, now);
}

// Sends what the socket takes now: the rest of the opening, then the rest of the part.
void StreamSender::flush(Stream& s, Clock::time_point now) {
  const std::string& opening = s.pending->parts->opening();
  while (!s.gone) {
    iovec iov[2];
    int count = 0;
    if (s.opening_left > 0)
      iov[count++] = {const_cast<char*>(opening.data() + opening.size() - s.opening_left),
                      s.opening_left};
    if (s.part && s.offset < s.part->size())
      iov[count++] = {const_cast<char*>(s.part->data() + s.offset), s.part->size() - s.offset};
    if (count == 0) {
      s.part.reset();  // sent whole: its buffer can go back to the free list
      return;
    }
    msghdr msg{};
    msg.msg_iov = iov;
    msg.msg_iovlen = size_t(count);
    const ssize_t sent = sendmsg(s.pending->fd, &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        s.gone = true;  // the client went (EPIPE, ECONNRESET)
      return;           // otherwise EPOLLOUT says when the socket takes more
    }
    s.sent += uint64_t(sent);
    size_t left = size_t(sent);
    const size_t from_opening = std::min(left, s.opening_left);
    s.opening_left -= from_opening;
    s.offset += left - from_opening;
    s.last_progress = now;
  }
}

void StreamSender::finish(Stream& s) {
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, s.pending->fd, nullptr);
  s.part.reset();
  {
    std::lock_guard lock(mutex_);
    --count_;
  }
  s.pending->done.set_value();  // the caller may close the socket from here on
}

void StreamSender::loop() {
  epoll_event events[64];
  int timeout_ms = -1;
  while (true) {
    const int n = epoll_wait(epoll_fd_, events, 64, timeout_ms);
    if (n < 0 && errno != EINTR) {
      spdlog::error("stream sender: epoll_wait: {}", std::strerror(errno));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const Clock::time_point now = Clock::now();
    for (int i = 0; i < n; ++i) {
      if (!events[i].data.ptr) {
        uint64_t count;
        [[maybe_unused]] const ssize_t got = ::read(wake_fd_, &count, sizeof count);
        continue;
      }
      Stream& s = *static_cast<Stream*>(events[i].data.ptr);
      if (events[i].events & (EPOLLERR | EPOLLHUP))
        s.gone = true;
      else if (events[i].events & EPOLLOUT)
        flush(s, now);
    }
    {
      std::lock_guard lock(mutex_);
      if (stopping_) break;
    }
    adopt_new_streams();

    // Each idle stream gets its hub's newest frame once it is newer than its last, or the same
    // one again after `resend`; a stream stuck on a part for `stall` is ended, and so is every
    // stream of a hub that stopped. Streams of one hub usually sit together: one look per run.
    Clock::time_point next = now + std::chrono::hours(1);
    FrameHub* looked_at = nullptr;
    std::shared_ptr<const EncodedFrame> frame;
    for (auto& owned : streams_) {
      Stream& s = *owned;
      if (s.pending->hub != looked_at) {
        looked_at = s.pending->hub;
        frame = looked_at->current();  // never a picture older than the pipeline's newest
      }
      if (looked_at->stopped()) s.gone = true;
      // A capped stream slower than one frame a second resends at its own rate.
      const Clock::duration resend =
          std::max<Clock::duration>(options_.resend, s.pending->limits.min_interval);
      if (!s.gone && !s.part && frame &&
          ((frame->sequence > s.seen && now >= s.due) || now - s.last_start >= resend))
        start_part(s, frame, now);
      if (s.gone) continue;
      // Ended when, with bytes waiting for it, the client has taken none for `stall`.
      if (const int queued = send_queue_bytes(s.pending->fd); queued >= 0) {
        const uint64_t taken = s.sent - uint64_t(queued);
        if (queued == 0 || taken > s.taken) s.took = now;
        s.taken = taken;
        if (queued > 0 && now - s.took >= options_.stall) {
          spdlog::info("stream on socket {} ended: the client took nothing for {} ms",
                       s.pending->fd, options_.stall.count());
          s.gone = true;
          continue;
        }
        if (queued > 0) next = std::min(next, s.took + options_.stall);
      }
      if (!s.part) {
        next = std::min(next, s.last_start + resend);
        if (frame && frame->sequence > s.seen) next = std::min(next, s.due);  // capped: waits
      } else if (now - s.last_progress >= options_.stall) {
        spdlog::info("stream on socket {} ended: the client took nothing for {} ms", s.pending->fd,
                     options_.stall.count());
        s.gone = true;
      } else {
        next = std::min(next, s.last_progress + options_.stall);
      }
    }
    std::vector<StreamParts*> left;  // of the streams that ended
    for (auto& owned : streams_)
      if (owned->gone) {
        left.push_back(owned->pending->parts);
        finish(*owned);
      }
    std::erase_if(streams_, [](const std::unique_ptr<Stream>& s) { return s->gone; });
    // A hub's last stream ended: its parts let go of their buffers (a channel nobody watches
    // keeps no part; the next stream makes one).
    for (StreamParts* parts : left)
      if (std::none_of(streams_.begin(), streams_.end(),
                       [parts](const auto& s) { return s->pending->parts == parts; }))
        parts->clear();
    timeout_ms = -1;
    if (!streams_.empty()) {
      const auto wait = std::chrono::ceil<std::chrono::milliseconds>(next - Clock::now());
      timeout_ms = int(std::clamp<int64_t>(wait.count(), 0, 3600 * 1000));
    }
  }
  // Stopping: every stream ends, so does any not yet adopted, and
  // run_stream refuses from now on.
  for (auto& owned : streams_) finish(*owned);
  streams_.clear();
  std::vector<std::shared_ptr<Pending>> incoming;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    incoming.swap(incoming_);
    count_ -= int(incoming.size());
  }
  for (auto& pending : incoming) pending->done.set_value();
}

}  // namespace hdrcast
