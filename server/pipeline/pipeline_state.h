// What the pipeline's stages share: the frames and options, the slot pools and the queues
// between the threads, the controls the HTTP threads write, the pacing clock, and the counters
// and timings that /api/state reads.
#pragma once

#include <concurrentqueue/blockingconcurrentqueue.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/image.h"
#include "exposure/exposure_controller.h"
#include "pipeline/frame_list.h"
#include "pipeline/pacing.h"
#include "pipeline/pipeline.h"
#include "pipeline/rate_meter.h"
#include "rgbe/kernels.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {

constexpr int kDecodedSlots = 4;
constexpr int kMappedSlots = 4;
constexpr int kEncodedFrames = 6 + 2 * 4;  // the full frames' and the renditions' (4 at most)
constexpr auto kPoll = std::chrono::milliseconds(50);
// A served source none of whose frames can be read is tried again after 0.5 s, then after
// twice as long each time, up to this.
constexpr auto kUnreadableBackoffMax = std::chrono::seconds(30);

// A decoded frame, from the decode thread to the map thread.
struct DecodedSlot {
  int64_t pos = 0;  // output position this frame was decoded for
  int64_t src = 0;  // index into the frame list
  uint64_t generation = 0;
  bool end = false;  // marker: the sequence ended (no loop)
  double decode_ms = 0;
  Clock::time_point decode_start;
  FloatImage rgb;  // direct view, and the envmap's key
  RgbeImage rgbe;  // envmap: the environment's texels; direct view: the frame (frames_stay_rgbe)
  bool has_float = true;  // rgb holds the frame (else rgbe alone does)
  RgbeToFloatParams decode;
};

// A mapped frame (YUV planes and its trace row), from the map thread to an encoder.
struct MappedSlot {
  Yuv420Image yuv;            // TonePath::fused_yuv
  std::vector<uint8_t> rgbx;  // TonePath::rgbx_turbojpeg (a bloom frame goes fused)
  bool is_rgbx = false;
  int width = 0, height = 0;
  TraceRow row;
  int quality = 85;
  Clock::time_point decode_start;  // of the frame's source, for the latency
  double unix_time = 0;            // when it was mapped (EncodedFrame::unix_time)
  // The frame's gain map: always with PipelineOptions::hdr, else while an HDR rendition is
  // wanted (has_gain_map says whether this frame has one).
  GainMap gain_map;
  bool has_gain_map = false;
};

// Slots of one kind: the pool that owns them and the free and full queues they travel in.
template <class Slot>
struct SlotQueues {
  explicit SlotQueues(int count) {
    for (int i = 0; i < count; ++i) {
      pool.push_back(std::make_unique<Slot>());
      free.enqueue(pool.back().get());
    }
  }
  std::vector<std::unique_ptr<Slot>> pool;
  moodycamel::BlockingConcurrentQueue<Slot*> free, full;
};

struct PipelineState {
  PipelineState(const Scene& scene, std::vector<FrameRef> frames, PipelineOptions options,
                FrameHub& hub, LiveParamsStore& params);

  const Scene& scene;
  FrameList frames;  // grows while a followed folder does
  const PipelineOptions options;
  FrameHub& hub;
  LiveParamsStore& params;
  const bool envmap, single, stay_rgbe;
  const TonePath tone_path;  // resolved: never `measured`
  const bool live;           // scene.follow
  const int encoders;        // JPEG encoder threads

  SlotQueues<DecodedSlot> decoded{kDecodedSlots};
  SlotQueues<MappedSlot> mapped{kMappedSlots};  // a null in `full` tells an encoder to finish

  // Control, written by the HTTP threads.
  std::atomic<bool> paused{false};
  std::atomic<int64_t> seek_to{-1};
  std::atomic<uint64_t> generation{0};
  std::atomic<bool> resume{false};  // a seek after the end
  // Plays on from source frame `src` (in range): the decoder jumps there, the map stage leaves
  // an end's hold.
  void seek(int64_t src) {
    seek_to = src;
    resume = true;
  }
  // Measure stability until this time (Clock ticks): a page that shows the live incoherence
  // asks again while it is open; with nobody asking, the frames do not pay for it.
  std::atomic<int64_t> stability_until{0};

  StopSignal stop;
  PacingClock clock;
  Clock::time_point start_time;
  double period() const { return clock.period(); }
  // A frame past its time in a paced run (the drop policy).
  bool late(int64_t pos) const { return options.realtime && clock.late(pos, paused.load()); }

  // Counters and timings.
  std::atomic<int64_t> frames_in{0}, frames_out{0}, dropped{0}, encoded{0}, nonfinite{0},
      unchanged{0};
  std::atomic<int64_t> last_src{0}, last_frame{0};
  RateMeter rate_in, rate_out;
  StageTimings timings;
  // A frame skipped as unreadable: counted by reason, logged once per frame and reason.
  void fail(int64_t src, const std::string& reason, const std::string& file,
            const std::string& message);
  std::map<std::string, int64_t> failures() const;
  std::optional<FrameFailure> last_failure() const;
  // Set by the decoder when a whole pass over the frames decoded none; cleared by a decode.
  std::atomic<bool> unreadable{false};
  // The exposure of the newest mapped frame.
  void set_last_exposure(const FrameExposure& fe, double out_mean);
  std::pair<FrameExposure, double> last_exposure() const;

  // Rises when a client attaches or asks for a frame, on the hub or a rendition.
  int64_t demand() const;

  // The run is over (every encoder finished, or stop()).
  void finish();
  void wait_finished();
  bool wait_finished_for(std::chrono::milliseconds timeout);  // true if finished
  std::atomic<bool> finished{false};

 private:
  mutable std::mutex failed_mutex_;
  std::map<std::string, int64_t> failed_;
  std::set<std::pair<int64_t, std::string>> logged_;
  std::optional<FrameFailure> last_failure_;
  mutable std::mutex exposure_mutex_;
  FrameExposure last_exposure_;
  double last_out_mean_ = 0;
  std::mutex done_mutex_;
  std::condition_variable done_cv_;
};

}  // namespace hdrcast
