// A channel's smaller renditions (`?width=W` on a stream or snapshot): each a hub of its own,
// filled by the encoders with the mapped frame scaled to that width, once per frame for every
// client of it, and only while someone watches it or asks for a snapshot. At most
// kMaxRenditions widths at a time: each costs a scale and an encode per frame (640 wide from
// 1080p: about 2.4 ms against the full frame's 3.5 ms encode, most of it the scaling), so
// clients asking for many widths can cost the box at most about that many encodes more.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>

#include "base/error.h"
#include "pipeline/frame_hub.h"

namespace hdrcast {

constexpr int kMaxRenditions = 4;
constexpr int kMinRenditionWidth = 32;

// A rendition an encoder is to make for the frame at hand.
struct RenditionTarget {
  int slot = -1;
  int width = 0;
  uint64_t generation = 0;  // of the slot's width: a publish for an older one is dropped
};

class Renditions {
 public:
  // The slot of `width` (taken if no slot has it and one is free), held until release(slot).
  // An error when every slot holds another width.
  Result<int> acquire(int width);
  void release(int slot);
  FrameHub& hub(int slot) { return slots_[size_t(slot)].hub; }
  // Streams attached to any rendition (they keep the channel running as its own do).
  int watchers() const;
  int64_t demand() const;  // the sum of the hubs' FrameHub::demand()
  // The renditions the next frame is needed for (clears their one-off requests); their count.
  int needed(std::array<RenditionTarget, kMaxRenditions>& out);
  // `frame` as the slot's newest, unless the slot went to another width since needed().
  void publish(const RenditionTarget& target, std::shared_ptr<EncodedFrame> frame);
  int widths() const;  // widths some stream or snapshot holds now
  void clear();        // every hub lets go of its frame (the channel stopped)
  void stop();         // every hub stops (the service stops)

 private:
  struct Slot {
    int width = 0;  // 0: free
    int users = 0;
    uint64_t generation = 0;
    FrameHub hub;
  };
  mutable std::mutex mutex_;  // guards width, users and generation
  std::array<Slot, kMaxRenditions> slots_;
};

}  // namespace hdrcast
