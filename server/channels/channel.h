// One channel of the service: a library entry, its hub and renditions, its live parameters
// and controls (kept while it is stopped), and the pipeline behind it while it runs. Started
// and stopped by the ChannelManager; a stopped channel holds no thread and no frame buffer.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/kernel_isa.h"
#include "exposure/live_params.h"
#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"
#include "pipeline/renditions.h"
#include "scene/scene_library.h"

namespace hdrcast {

using SteadyClock = std::chrono::steady_clock;
// How long one request for the live stability measures keeps them on (the page asks every
// second while it is open).
constexpr double kStabilityWanted = 10.0;

class Channel {
 public:
  // `frame_cache_budget`: the service's bound on all channels' frame caches (null: none).
  Channel(LibraryScene entry, KernelIsa isa, uint64_t max_frame_pixels = kDefaultMaxFramePixels,
          size_t frame_cache_bytes = 0,
          std::shared_ptr<FrameCacheBudget> frame_cache_budget = nullptr);
  ~Channel();  // stop()
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;

  const std::string& name() const { return entry_.name; }
  const LibraryScene& entry() const { return entry_; }
  FrameHub& hub() { return hub_; }
  // The other renditions (`?width=W`, `?hdr=1`, a playlist's letterbox), a hub each.
  Renditions& renditions() { return renditions_; }
  LiveParamsStore& params() { return params_; }
  std::mutex& params_mutex() { return params_mutex_; }  // read-modify-write of the params

  bool running() const;
  int viewers() const { return hub_.watchers() + renditions_.watchers(); }
  // Lists the frames afresh and starts the pipeline; nothing if it runs already.
  Result<void> start();
  // Joins the pipeline's threads and frees its buffers and the hub's frame; idempotent.
  void stop();

  void touch() { last_use_.store(SteadyClock::now().time_since_epoch().count()); }
  SteadyClock::time_point last_use() const {
    return SteadyClock::time_point(SteadyClock::duration(last_use_.load()));
  }

  // Controls: kept across a stop, applied again at the next start.
  void pause();
  void play();
  void seek(int64_t src_frame);
  // The running pipeline measures stability for the next few seconds (a page shows it).
  void want_stability();

  // The pipeline's snapshot while it runs; a stopped channel's from its scene.
  PipelineSnapshot snapshot() const;
  std::vector<TraceRow> trace(size_t last) const;
  int starts() const;  // runs so far

  // A small JPEG of the channel: from the newest frame while it streams (made again at most
  // every two seconds), else a poster (its middle frame, tone mapped once and kept). One
  // poster is made at a time in the process, within kPosterTime; a caller waits at most
  // kPosterWait for another's. A poster that failed is tried again only after a backoff
  // (doubling from kPosterRetry), and until then its error is the answer.
  Result<std::shared_ptr<const std::vector<uint8_t>>> thumbnail();

  // Why the channel cannot show its frames, if it cannot (else nothing): its frames could not
  // be listed at its last start, a whole pass over them decoded none, or its poster failed.
  struct Fault {
    std::string what;     // "start", "frames" or "poster"
    std::string message;  // the one-line error, naming the file
    std::string file;     // the file at fault, when one is known
    double unix_time = 0;
  };
  std::optional<Fault> fault() const;
  // `message` as a viewer may read it: the channel's folders, and any other, cut from it.
  std::string viewer_text(const std::string& message) const;
  // Ends the poster being made, and any wait for one, for good (the service stops).
  void cancel_poster();

  static constexpr auto kPosterTime = std::chrono::seconds(20);
  static constexpr auto kPosterWait = std::chrono::seconds(5);
  static constexpr auto kPosterRetry = std::chrono::seconds(5);

 private:
  // The poster, or why not (and the file that failed, if one did).
  Result<std::shared_ptr<const std::vector<uint8_t>>> make_poster(std::string& failed_file);
  void set_fault(std::optional<Fault>& slot, std::string what, const Error& e,
                 std::string file = "");

  const LibraryScene entry_;
  const KernelIsa isa_;
  const uint64_t max_frame_pixels_;
  const size_t frame_cache_bytes_;  // the pipeline's, made and freed with it
  const std::shared_ptr<FrameCacheBudget> frame_cache_budget_;
  const StagePlan plan_;
  FrameHub hub_;
  Renditions renditions_;
  LiveParamsStore params_;
  std::mutex params_mutex_;
  std::atomic<SteadyClock::rep> last_use_{0};

  mutable std::mutex mutex_;  // guards what follows
  std::unique_ptr<Pipeline> pipeline_;
  bool paused_ = false;
  int starts_ = 0;

  std::optional<Fault> start_fault_;  // guarded by mutex_

  mutable std::mutex thumbnail_mutex_;  // guards what follows; never held across a wait
  std::condition_variable poster_done_;
  bool poster_making_ = false;
  std::atomic<bool> poster_cancelled_{false};  // read without the lock, in the waits
  std::shared_ptr<const std::vector<uint8_t>> poster_, live_;
  std::optional<Fault> poster_fault_;
  Error poster_error_{ErrorCode::corrupt, ""};
  SteadyClock::time_point poster_retry_at_{};
  SteadyClock::duration poster_backoff_ = kPosterRetry;
  int64_t live_sequence_ = 0;
  SteadyClock::time_point live_made_;
};

}  // namespace hdrcast
