// One thread that sends every MJPEG stream of every channel: each stream's socket is
// non-blocking in one epoll set, and the thread wakes once per new frame for all of them,
// instead of one thread per stream waking per frame (a context switch each, which dominated the
// cost of 100 clients). It owns the MJPEG framing: each watched hub's parts, made once per frame
// for all its streams and let go when its last stream ends.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "http/stream_parts.h"
#include "pipeline/frame_hub.h"

namespace hdrcast {

struct StreamSenderOptions {
  // The last frame goes out again after this long without a new one.
  std::chrono::milliseconds resend{1000};
  // A stream whose socket takes no byte of a pending part for this long is ended (a client
  // that stopped reading), as cpp-httplib's write timeout ends a blocked write.
  std::chrono::milliseconds stall{2000};
  std::string boundary = kMjpegBoundary;  // between the parts
};

// What one client asked of its stream (`?fps=N`).
struct StreamLimits {
  // At least this long, on average, between the starts of two parts (zero: every new frame).
  // Each part goes out with the newest frame at its due time, never a burst of old ones.
  std::chrono::steady_clock::duration min_interval{0};
};

class StreamSender {
 public:
  explicit StreamSender(StreamSenderOptions options = {});
  ~StreamSender();  // stop()
  StreamSender(const StreamSender&) = delete;
  StreamSender& operator=(const StreamSender&) = delete;

  // The hub wakes the sender on each publish and on its stop (it takes the hub's listener, until
  // stop()). Every hub a stream comes from must be watched, and outlive the sender's stop().
  void watch(FrameHub& hub);

  // Sends the stream of `hub`'s frames on the connected socket `fd` (its response headers
  // already written): the opening boundary, the newest frame's part, then each newer one,
  // skipping frames the client is too slow for. Blocks the caller until the client goes,
  // stalls, the hub stops, or stop(); `fd` is back in blocking mode and still open when it
  // returns. False if the sender had already stopped or `hub` is not watched.
  bool run_stream(int fd, FrameHub& hub, StreamLimits limits = {});
  // Ends every stream and the thread; idempotent.
  void stop();

  int streams() const;  // streams being sent now

 private:
  struct Stream;
  struct Pending;
  void loop();
  void wake() const;
  void adopt_new_streams();
  void start_part(Stream& s, const std::shared_ptr<const EncodedFrame>& frame,
                  std::chrono::steady_clock::time_point now);
  void flush(Stream& s, std::chrono::steady_clock::time_point now);
  void finish(Stream& s);

  const StreamSenderOptions options_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;          // eventfd: a new frame, a new stream, or stop
  mutable std::mutex mutex_;  // guards incoming_, stopping_ and count_
  std::vector<std::shared_ptr<Pending>> incoming_;
  bool stopping_ = false;
  int count_ = 0;
  // Each watched hub's parts (guarded by mutex_; a part is made on the sender thread alone).
  std::unordered_map<FrameHub*, std::unique_ptr<StreamParts>> watched_;
  std::vector<std::unique_ptr<Stream>> streams_;  // the sender thread's alone
  std::thread thread_;
};

}  // namespace hdrcast
