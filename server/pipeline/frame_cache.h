// The JPEGs a channel made, kept for when the same frame comes round again with everything
// that decides its bytes the same (a loop with a fixed exposure, or an adaptation that has
// converged): the stream sends those bytes and the frame is neither tone mapped nor encoded.
// Exact keys only, so a cached frame is byte for byte what the pipeline would make.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "pipeline/frame_cache_budget.h"
#include "pipeline/frame_list.h"
#include "scene/scene.h"
#include "tonemap/kernels.h"

namespace hdrcast {

// Everything that decides a frame's JPEG: the source frame (its index and its file as it was
// when it was read), the curve as the kernels get it, the effects and what they apply, the
// quality and the gain map.
struct FrameCacheKey {
  int64_t src = -1;
  FrameList::FileStamp file;
  ToneKernelParams tone;
  std::optional<BloomSettings> bloom;
  bool blue_shift = false;
  double effect_exposure = 0, effect_adapted = 0;
  int quality = 0;
  bool gain_map = false;
  double hdr_max_stops = 0;
  bool operator==(const FrameCacheKey&) const = default;
};

struct CachedFrame {
  std::vector<uint8_t> jpeg;
  int width = 0, height = 0;
  double out_mean = 0;  // the trace row's figure of the frame as it was made
};

class FrameCache {
 public:
  // `budget`, when given, is the service's (FrameCacheBudget): a frame is kept only if it fits
  // both, and what the cache holds is given back as it goes.
  explicit FrameCache(size_t capacity_bytes, std::shared_ptr<FrameCacheBudget> budget = nullptr)
      : capacity_(capacity_bytes), budget_(std::move(budget)) {}
  ~FrameCache();
  FrameCache(const FrameCache&) = delete;
  FrameCache& operator=(const FrameCache&) = delete;

  // The frame made under `key`, if kept.
  std::shared_ptr<const CachedFrame> find(const FrameCacheKey& key);
  // Keeps a frame just made, in place of the source's frame kept before (another curve, or its
  // file before it changed). While the cache is full a frame of another source is not kept (a
  // loop longer than the cache then hits on the frames it holds, where evicting the oldest
  // would hit on none). The same while the service's budget is spent.
  void insert(const FrameCacheKey& key, std::shared_ptr<const CachedFrame> frame);
  void clear();
  // Whether a frame of source `src` with its file as `file` is kept (under any curve) and, if
  // `after_a_hit`, the last look-up of that source found it: its decode may be left out, the
  // map stage decoding it only if it then needs the pixels. (An adaptation still converging
  // misses frame after frame; a decode left out each time would be done late by the map
  // stage, so then the decoder decodes.)
  bool holds(int64_t src, const FrameList::FileStamp& file, bool after_a_hit) const;
  // The key metered on a source frame, under the key settings it was metered with, so a frame
  // whose decode was left out can be adapted to.
  void note_key(int64_t src, const FrameList::FileStamp& file, const KeySettings& settings,
                double key);
  std::optional<double> key_of(int64_t src, const FrameList::FileStamp& file,
                               const KeySettings& settings) const;

  struct Counts {
    int64_t hits = 0, misses = 0, entries = 0, bytes = 0, capacity = 0;
  };
  Counts counts() const;

 private:
  void forget(size_t bytes);  // fewer bytes held, given back to the budget; under mutex_
  struct Entry {
    FrameCacheKey key;
    std::shared_ptr<const CachedFrame> frame;
    bool found_last = false;  // the source's last look-up found it (it is made on a miss)
  };
  const size_t capacity_;
  const std::shared_ptr<FrameCacheBudget> budget_;
  mutable std::mutex mutex_;
  std::map<int64_t, Entry> by_src_;  // one frame a source
  struct MeteredKey {
    FrameList::FileStamp file;
    KeySettings settings;
    double key = 0;
  };
  std::map<int64_t, std::vector<MeteredKey>> keys_;  // by source frame, a few each at most
  size_t bytes_ = 0;
  int64_t hits_ = 0, misses_ = 0;
};

}  // namespace hdrcast
