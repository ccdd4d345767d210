// Events per second over the last two seconds (frames in, frames out), from a ring of
// timestamps: an unbiased rate even when frames come in bursts. Thread-safe.
#pragma once

#include <array>
#include <chrono>
#include <mutex>

namespace hdrcast {

class RateMeter {
 public:
  using Clock = std::chrono::steady_clock;
  void tick(Clock::time_point t = Clock::now()) {
    std::lock_guard lock(mutex_);
    times_[next_++ % times_.size()] = t;
  }
  double per_second(Clock::time_point now = Clock::now()) const {
    std::lock_guard lock(mutex_);
    const size_t n = std::min(next_, times_.size());
    if (n < 2) return 0;
    const Clock::time_point newest = times_[(next_ - 1) % times_.size()];
    if (now - newest > std::chrono::seconds(2)) return 0;  // stalled
    size_t k = 1;  // events after the oldest one still inside the window
    Clock::time_point oldest = newest;
    for (; k < n; ++k) {
      const Clock::time_point t = times_[(next_ - 1 - k) % times_.size()];
      if (newest - t > std::chrono::seconds(2)) break;
      oldest = t;
    }
    const double span = std::chrono::duration<double>(newest - oldest).count();
    return span > 0 ? double(k - 1) / span : 0;
  }

 private:
  mutable std::mutex mutex_;
  std::array<Clock::time_point, 512> times_{};
  size_t next_ = 0;
};

}  // namespace hdrcast
