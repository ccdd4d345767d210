// Pacing: the clock that says when output position p is due (origin + p / fps), the drop
// rule for late frames, and the stop signal every pipeline thread sleeps on.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace hdrcast {

using Clock = std::chrono::steady_clock;

// Set once by Pipeline::stop(); wakes every sleep_until at once.
class StopSignal {
 public:
  void stop();
  bool stopped() const { return stopped_.load(); }
  // Sleeps until `t` or the stop, whichever comes first.
  void sleep_until(Clock::time_point t);

 private:
  std::atomic<bool> stopped_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
};

class PacingClock {
 public:
  explicit PacingClock(double fps) : period_(1.0 / fps) {}
  double period() const { return period_; }
  Clock::duration period_duration() const;
  // When output position `pos` is due.
  Clock::time_point due(int64_t pos) const;
  // Position `pos` is due now: after a seek, a pause or the start.
  void reset(int64_t pos);
  // More than one period past its time: the frame is dropped (never while paused).
  bool late(int64_t pos, bool paused) const;

 private:
  double period_;
  mutable std::mutex mutex_;
  Clock::time_point origin_;
  int64_t origin_pos_ = 0;
};

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Now, in seconds since the Unix epoch (what the trace, the parts and the faults carry).
inline double unix_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace hdrcast
