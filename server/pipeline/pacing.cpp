// The pacing clock and the stop signal.
#include "pipeline/pacing.h"

namespace hdrcast {

void StopSignal::stop() {
  {
    std::lock_guard lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

void StopSignal::sleep_until(Clock::time_point t) {
  std::unique_lock lock(mutex_);
  cv_.wait_until(lock, t, [&] { return stopped_.load(); });
}

Clock::duration PacingClock::period_duration() const {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_));
}

Clock::time_point PacingClock::due(int64_t pos) const {
  std::lock_guard lock(mutex_);
  return origin_ + std::chrono::duration_cast<Clock::duration>(
                       std::chrono::duration<double>(double(pos - origin_pos_) * period_));
}

void PacingClock::reset(int64_t pos) {
  std::lock_guard lock(mutex_);
  origin_ = Clock::now();
  origin_pos_ = pos;
}

bool PacingClock::late(int64_t pos, bool paused) const {
  if (paused) return false;
  return Clock::now() > due(pos) + period_duration();
}

}  // namespace hdrcast
