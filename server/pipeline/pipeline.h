// The playback pipeline: named, pinned threads joined by moodycamel queues over pools of
// preallocated buffers. "decode" reads and decodes frames (core 0); "map" computes the key,
// adaptation and tone map, or renders the envmap scene (core 1); "encode" makes the JPEG and
// publishes it, one encoder on each core taking frames in turn and publishing them in order.
// Only the stages the scene needs run (plan()).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "base/kernel_isa.h"
#include "exposure/live_params.h"
#include "gain_map/gain_map.h"
#include "pipeline/frame_cache_budget.h"
#include "pipeline/frame_hub.h"
#include "pipeline/path_choice.h"
#include "pipeline/stage_stats.h"
#include "pipeline/trace_log.h"
#include "scene/frame_sequence.h"
#include "scene/scene.h"
#include "scene/stage_plan.h"

namespace hdrcast {

// The default of PipelineOptions::max_frame_pixels: 8192 x 4096 (an 8K panorama), about
// 0.5 GiB a slot, 2 GiB for the four decoded slots.
constexpr uint64_t kDefaultMaxFramePixels = uint64_t(8192) * 4096;

// Nice levels the JPEG encoder on the map thread's core runs below the other threads, when
// the threads are pinned (docs/design/pipeline.md has the measurement).
constexpr int kBesideMapNice = 5;

struct PipelineOptions {
  bool realtime = true;        // pace output at the scene's fps; late frames are dropped
  int64_t max_frames = -1;     // stop after this many output frames (-1: until stop())
  bool encode_always = false;  // render and soak: encode every frame, watched or not
  bool pin_threads = true;
  // Helper threads (on the decode core) that take a share of the map stage's rows: the key,
  // the shader and the tone map. 0: the map thread does all of it.
  int row_helpers = 1;
  // Keep frames as RGBE bytes from decode to tone map where the scene allows it
  // (frames_stay_rgbe); false always decodes to float. Unset: as measured_paths finds faster
  // on this machine (pipeline/path_choice.h).
  std::optional<bool> rgbe_frames;
  // JPEG encoder threads, one pinned to each core in turn (at most one on a one-core
  // machine). Each takes the next mapped frame; frames are published in order.
  int encoders = 2;
  KernelIsa isa = KernelIsa::scalar;
  // From tone map to JPEG: fused YUV or RGBX through TurboJPEG's conversion, by default
  // whichever measured_paths finds faster on this machine.
  TonePath tone_path = TonePath::measured;
  // Measure the output's stability frame by frame (core/stability: temporal incoherence,
  // brightness change) into the trace rows; soak and render --trace ask for it, nothing else
  // pays for it. The key is then measured in every mode (none included).
  bool stability = false;
  // Every frame as an Ultra HDR JPEG: the SDR picture with a gain map that gives HDR screens
  // the frame back (core/gain_map; render --hdr), from RGBE or float frames as the path has
  // them.
  std::optional<GainMapSettings> hdr;
  // The smaller renditions to make while someone watches them (a served channel's); null:
  // none. Must outlive the pipeline.
  class Renditions* renditions = nullptr;
  // Called for every output frame in order, on an encode thread, one call at a time (its
  // JPEG empty when not encoded).
  std::function<void(const EncodedFrame&, const TraceRow&)> on_frame;
  // End the run when a whole pass over the frames decoded none (render, soak, a poster); else
  // the decoder tries again after a backoff that doubles up to kUnreadableBackoffMax (a served
  // channel, whose files may yet be fixed or written).
  bool end_when_unreadable = false;
  // The largest frame taken, in pixels (a larger one is skipped before anything is
  // allocated for it): a frame costs about 16 bytes a pixel in each of the pool's slots.
  uint64_t max_frame_pixels = kDefaultMaxFramePixels;
  // Keep the JPEGs made, up to this many bytes, and send them again when a frame comes round
  // with everything that decides its bytes the same (pipeline/frame_cache.h). 0: off (render
  // and soak measure the pipeline, so they make every frame unless asked). Not with the
  // stability measures, an envmap scene or a rendition watched.
  size_t frame_cache_bytes = 0;
  // The service's bound on all channels' frame caches together (pipeline/frame_cache_budget.h);
  // null: this cache's own alone.
  std::shared_ptr<FrameCacheBudget> frame_cache_budget;
};

// The newest frame that could not be read: why, which file, and when.
struct FrameFailure {
  std::string reason;   // as counted in PipelineSnapshot::failed ("format", "missing", ...)
  std::string file;     // its path
  std::string message;  // the reader's one line (file and position)
  double unix_time = 0;
};

struct PipelineSnapshot {
  std::string scene;
  StagePlan plan;
  std::string tone_path;     // fused-yuv or rgbx-turbojpeg (to_string(TonePath))
  bool rgbe_frames = false;  // frames stay RGBE bytes from decode to tone map
  // The frames' file format (RGBE, OpenEXR, PFM, TIFF: the first frame's), and the form they
  // are decoded into ("rgbe" bytes or "float" RGB).
  std::string frame_format, frame_form;
  std::string frame_samples;  // a float format's stored samples: half, float, uint ("" for RGBE)
  int64_t frame = 0, src_frame = 0, frames_in = 0, frames_out = 0, dropped = 0, encoded = 0;
  // Held frames (paused, ended, one frame) neither mapped nor encoded again: nothing that
  // decides their bytes had changed and every client had them.
  int64_t unchanged = 0;
  // The frame cache (PipelineOptions::frame_cache_bytes): frames it held (neither tone mapped
  // nor encoded again), frames looked up and made, what it holds and may hold.
  int64_t cache_hits = 0, cache_misses = 0, cache_entries = 0, cache_bytes = 0, cache_capacity = 0;
  int64_t cache_decodes_left = 0;  // frames not decoded: the cache held them
  double fps = 0, fps_in = 0, fps_out = 0;
  double key = 0, target = 0, adapted = 0, exposure = 0, out_mean = 0;
  bool paused = false, finished = false;
  size_t source_frames = 0;                           // known now (a followed folder's grow)
  bool live = false;                                  // the source is a followed folder
  std::map<std::string, int64_t> failed;              // by reason
  std::map<std::string, StageStats::Summary> stages;  // by stage name
  int64_t nonfinite = 0;
  // No frame of a whole pass over the source could be read (and none since); last_failure
  // says which and why.
  bool unreadable = false;
  std::optional<FrameFailure> last_failure;
};

// "no frame of SCENE could be read (FILE: WHY)": the one line a run that ended unreadable says.
std::string no_frame_read_message(const std::string& scene,
                                  const std::optional<FrameFailure>& last);
std::string no_frame_read_message(const PipelineSnapshot& s);

class Pipeline {
 public:
  Pipeline(Scene scene, std::vector<FrameRef> frames, PipelineOptions options, FrameHub& hub,
           LiveParamsStore& params);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void start();
  void stop();  // joins the threads; idempotent
  // Blocks until max_frames were output, the sequence ended (no loop, not realtime), no frame
  // could be read (end_when_unreadable) or stop().
  void wait();
  // wait() for at most `timeout`; true if the run is over.
  bool wait_for(std::chrono::milliseconds timeout);
  void pause();
  void play();
  void seek(int64_t src_frame);  // source frame index, clamped
  // Measure the stability (PipelineOptions::stability) for the next `seconds`, from now.
  void want_stability(double seconds);

  const StagePlan& plan() const { return plan_; }
  const Scene& scene() const { return scene_; }
  TraceLog& trace() { return trace_; }
  PipelineSnapshot snapshot() const;
  // While no frame of a whole pass could be read: the newest failure (a snapshot's
  // `unreadable` and `last_failure`, without the rest of a snapshot).
  std::optional<FrameFailure> unreadable() const;

 private:
  struct Impl;
  Scene scene_;
  StagePlan plan_;
  TraceLog trace_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdrcast
