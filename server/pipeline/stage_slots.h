// The slots frames travel in between the stages (decoded, mapped) and the queues that carry
// them: the pipeline owns the pools; a slot belongs to whichever queue or stage holds it.
#pragma once

#include <concurrentqueue/blockingconcurrentqueue.h>

#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "base/image.h"
#include "gain_map/gain_map.h"
#include "pipeline/frame_cache.h"
#include "pipeline/frame_list.h"
#include "pipeline/pacing.h"
#include "pipeline/pipeline.h"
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
  FrameList::FileStamp file;  // the file as it was before it was read (with the frame cache)
  // False: the frame cache holds this frame's JPEG, so it was not read; the map stage reads it
  // (decoded_now) only if it needs the pixels after all.
  bool decoded = true;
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
  // From the frame cache: the frame's JPEG, made before (nothing above was written but the
  // row). Else, with the cache on, the key the encoder keeps this frame's JPEG under.
  std::shared_ptr<const CachedFrame> cached;
  std::optional<FrameCacheKey> cache_key;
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

}  // namespace hdrcast
