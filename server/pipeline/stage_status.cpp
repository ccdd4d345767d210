// The stage status types: the seek hand-over, the last exposure, the failure log, the run's end.
#include "pipeline/stage_status.h"

#include <spdlog/spdlog.h>

namespace hdrcast {

std::optional<int64_t> PlaybackControls::take_seek() {
  const int64_t src = seek_to_.exchange(-1);
  return src >= 0 ? std::optional<int64_t>(src) : std::nullopt;
}

void MapStatus::set_last_exposure(const FrameExposure& fe, double out_mean) {
  std::lock_guard lock(mutex_);
  last_exposure_ = fe;
  last_out_mean_ = out_mean;
}

std::pair<FrameExposure, double> MapStatus::last_exposure() const {
  std::lock_guard lock(mutex_);
  return {last_exposure_, last_out_mean_};
}

void FailureLog::fail(int64_t src, const std::string& reason, const std::string& file,
                      const std::string& message) {
  const double now = unix_seconds();
  std::lock_guard lock(mutex_);
  ++counts_[reason];
  last_ = FrameFailure{reason, file, message, now};
  if (logged_.size() < 10000 && logged_.insert({src, reason}).second)
    spdlog::warn("frame {} skipped ({}): {}", src, reason, message);
}

std::map<std::string, int64_t> FailureLog::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

std::optional<FrameFailure> FailureLog::last() const {
  std::lock_guard lock(mutex_);
  return last_;
}

void RunEnd::finish() {
  finished_ = true;
  std::lock_guard lock(mutex_);
  cv_.notify_all();
}

void RunEnd::wait() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return finished_.load(); });
}

bool RunEnd::wait_for(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return finished_.load(); });
}

const char* to_string(StoredSamples s) {
  switch (s) {
    case StoredSamples::half:
      return "half";
    case StoredSamples::float32:
      return "float";
    case StoredSamples::uint32:
      return "uint";
    case StoredSamples::none:
      break;
  }
  return "";
}

}  // namespace hdrcast
