// PipelineState: the shared counters, failures and the end of the run.
#include "pipeline/pipeline_state.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "pipeline/renditions.h"

namespace hdrcast {

PipelineState::PipelineState(const Scene& sc, std::vector<FrameRef> f, PipelineOptions o,
                             FrameHub& h, LiveParamsStore& p)
    : scene(sc),
      frames(sc, std::move(f)),
      options(std::move(o)),
      hub(h),
      params(p),
      envmap(sc.view == ViewKind::envmap),
      single(frames.size() == 1 && !sc.follow),
      stay_rgbe(
          frames_stay_rgbe(sc) &&
          (options.rgbe_frames ? *options.rgbe_frames : measured_paths(options.isa).rgbe_frames)),
      tone_path(options.tone_path == TonePath::measured ? measured_paths(options.isa).tone
                                                        : options.tone_path),
      live(sc.follow),
      encoders(std::thread::hardware_concurrency() >= 2 ? std::clamp(options.encoders, 1, 2) : 1),
      clock(sc.fps) {}

void PipelineState::fail(int64_t src, const std::string& reason, const std::string& file,
                         const std::string& message) {
  const double now = unix_seconds();
  std::lock_guard lock(failed_mutex_);
  ++failed_[reason];
  last_failure_ = FrameFailure{reason, file, message, now};
  if (logged_.size() < 10000 && logged_.insert({src, reason}).second)
    spdlog::warn("frame {} skipped ({}): {}", src, reason, message);
}

std::map<std::string, int64_t> PipelineState::failures() const {
  std::lock_guard lock(failed_mutex_);
  return failed_;
}

std::optional<FrameFailure> PipelineState::last_failure() const {
  std::lock_guard lock(failed_mutex_);
  return last_failure_;
}

int64_t PipelineState::demand() const {
  return hub.demand() + (options.renditions ? options.renditions->demand() : 0);
}

void PipelineState::set_last_exposure(const FrameExposure& fe, double out_mean) {
  std::lock_guard lock(exposure_mutex_);
  last_exposure_ = fe;
  last_out_mean_ = out_mean;
}

std::pair<FrameExposure, double> PipelineState::last_exposure() const {
  std::lock_guard lock(exposure_mutex_);
  return {last_exposure_, last_out_mean_};
}

void PipelineState::finish() {
  finished = true;
  std::lock_guard lock(done_mutex_);
  done_cv_.notify_all();
}

void PipelineState::wait_finished() {
  std::unique_lock lock(done_mutex_);
  done_cv_.wait(lock, [&] { return finished.load(); });
}

bool PipelineState::wait_finished_for(std::chrono::milliseconds timeout) {
  std::unique_lock lock(done_mutex_);
  return done_cv_.wait_for(lock, timeout, [&] { return finished.load(); });
}

}  // namespace hdrcast
