// The newest encoded frame, shared by every client: published once per frame, read by each
// stream without copying; waiters wake on a new frame, on a timeout (the once-a-second
// re-send) or on shutdown. Counts the streams watching, so encoding can stop when none do.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace hdrcast {

struct EncodedFrame {
  std::vector<uint8_t> jpeg;
  int64_t sequence = 0;  // from FrameHub::next_sequence(): rises over every run on one hub
  int64_t frame = 0;     // output frame number
  int width = 0, height = 0;
  // Wall-clock time the frame was mapped, seconds since the Unix epoch (the parts' X-Timestamp,
  // as ustreamer sends one): a client on another machine can tell how old a frame is.
  double unix_time = 0;
};

class FrameHub {
 public:
  void publish(std::shared_ptr<const EncodedFrame> frame);
  // The sequence number for the next frame published: 1, 2, ... for the hub's life, so a
  // stream's "newer than the last I sent" holds across restarts of the pipeline behind it.
  int64_t next_sequence() { return ++sequence_; }
  // Lets go of the newest frame (a stopped channel keeps no frame buffer).
  void clear();
  std::shared_ptr<const EncodedFrame> latest() const;
  // The newest frame while it is still the picture the pipeline would show: null once a newer
  // frame was made without being encoded here (nobody watched), until the next publish. A new
  // stream's first part and a snapshot come from this, so they are never an old picture.
  std::shared_ptr<const EncodedFrame> current() const;
  // A frame newer than latest() went by unencoded (called in output order).
  void mark_stale();
  // The newest frame once its sequence is above `seen`, or the current one after `timeout`
  // (null if there is none yet); null at once after stop().
  std::shared_ptr<const EncodedFrame> wait_newer(int64_t seen,
                                                 std::chrono::milliseconds timeout) const;
  void stop();
  bool stopped() const { return stopped_.load(); }
  // Called under the hub's lock after each publish and on stop, so it must be quick and must not
  // call back into the hub (the stream sender writes to an eventfd). Empty to remove.
  void set_listener(std::function<void()> listener);
  // Every frame published here is published again on `to` (a copy numbered by `to`), until
  // set_relay(nullptr): a playlist's hub takes the frames of the channel on air. `to` must
  // not relay back.
  void set_relay(FrameHub* to);

  // Streams currently attached, and requests for a fresh frame (a snapshot with no stream).
  void attach() {
    ++watchers_;
    ++demand_;
  }
  void detach() { --watchers_; }
  int watchers() const { return watchers_.load(); }
  void want_frame() {
    wanted_.store(true);
    ++demand_;
  }
  // Rises with every attach and every request for a frame: a held frame that has not changed
  // since the last one mapped need not be mapped again unless this rose (a newcomer has none).
  int64_t demand() const { return demand_.load(); }
  // True when someone needs the next frame encoded; clears a one-off request.
  bool frame_needed() { return watchers_.load() > 0 || wanted_.exchange(false); }
  // The same without clearing the request: whether frame_needed() would say so now.
  bool frame_wanted() const { return watchers_.load() > 0 || wanted_.load(); }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::shared_ptr<const EncodedFrame> latest_;
  bool stale_ = false;  // latest_ is older than the pipeline's newest frame
  std::function<void()> listener_;
  FrameHub* relay_ = nullptr;
  std::atomic<bool> stopped_{false};
  std::atomic<int> watchers_{0};
  std::atomic<bool> wanted_{false};
  std::atomic<int64_t> demand_{0};
  std::atomic<int64_t> sequence_{0};
};

}  // namespace hdrcast
