// What each owner of the running pipeline writes, one type per writer: the controls the HTTP
// threads set, the status of the decode, map and encode stages, the failure log, the run's end.
// /api/state reads them all through Pipeline::snapshot().
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include "exposure/exposure_controller.h"
#include "pipeline/pacing.h"
#include "pipeline/pipeline.h"
#include "pipeline/rate_meter.h"

namespace hdrcast {

// Written by the HTTP threads (through Pipeline), the folder watch and the decoder's re-reads;
// read by the stages.
class PlaybackControls {
 public:
  void set_paused(bool paused) { paused_ = paused; }
  bool paused() const { return paused_.load(); }
  // Plays on from source frame `src` (in range); the decoder takes the request.
  void seek(int64_t src) { seek_to_ = src; }
  bool seek_asked() const { return seek_to_.load() >= 0; }
  std::optional<int64_t> take_seek();  // the decode stage's
  // Measure stability until `until`: a page that shows the live incoherence asks again while
  // it is open; with nobody asking, the frames do not pay for it.
  void want_stability_until(Clock::time_point until) {
    stability_until_ = until.time_since_epoch().count();
  }
  bool stability_wanted(Clock::time_point now) const {
    return now.time_since_epoch().count() < stability_until_.load();
  }

 private:
  std::atomic<bool> paused_{false};
  std::atomic<int64_t> seek_to_{-1};
  std::atomic<int64_t> stability_until_{0};  // Clock ticks
};

// Written by the decode stage alone.
struct DecodeStatus {
  // Rises at each seek the decoder takes and when a followed folder grows after the end:
  // frames of an older generation are not shown, and an end of an older one holds no more.
  std::atomic<uint64_t> generation{0};
  std::atomic<int64_t> frames_in{0};
  std::atomic<int64_t> skipped_late{0};   // too late to be shown: never decoded
  std::atomic<int64_t> left_to_cache{0};  // not decoded: the frame cache holds the frame
  RateMeter rate_in;
  // A whole pass over the frames decoded none; cleared by the next decode.
  std::atomic<bool> unreadable{false};
  // How the last float-format frame stored its samples (0 none yet, else a StoredSamples).
  std::atomic<int> stored_samples{0};
};

// A float frame's samples as its file stores them (`/api/state`'s frame_samples).
enum class StoredSamples { none = 0, half = 1, float32 = 2, uint32 = 3 };
const char* to_string(StoredSamples s);

// Written by the map stage alone.
class MapStatus {
 public:
  std::atomic<int64_t> dropped_late{0};  // late, for a newer frame already decoded
  std::atomic<int64_t> dropped_busy{0};  // no mapped slot free: the encoders are behind
  std::atomic<int64_t> unchanged{0};     // a held frame whose output every client has
  std::atomic<int64_t> nonfinite{0};     // trace values that were not finite
  std::atomic<int64_t> last_src{0}, last_frame{0};
  void set_last_exposure(const FrameExposure& fe, double out_mean);
  std::pair<FrameExposure, double> last_exposure() const;

 private:
  mutable std::mutex mutex_;
  FrameExposure last_exposure_;
  double last_out_mean_ = 0;
};

// Written by the encoder threads (the in-order publisher runs on them).
struct OutputStatus {
  std::atomic<int64_t> encoded{0};
  std::atomic<int64_t> frames_out{0};
  RateMeter rate_out;
};

// Frames skipped as unreadable or unencodable, by reason; each frame and reason logged once.
// Written by the decode and encode stages (under its own lock).
class FailureLog {
 public:
  void fail(int64_t src, const std::string& reason, const std::string& file,
            const std::string& message);
  std::map<std::string, int64_t> counts() const;
  std::optional<FrameFailure> last() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> counts_;
  std::set<std::pair<int64_t, std::string>> logged_;
  std::optional<FrameFailure> last_;
};

// The run is over: every encoder finished, or Pipeline::stop().
class RunEnd {
 public:
  void finish();
  bool finished() const { return finished_.load(); }
  void wait();
  bool wait_for(std::chrono::milliseconds timeout);  // true if finished

 private:
  std::atomic<bool> finished_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace hdrcast
