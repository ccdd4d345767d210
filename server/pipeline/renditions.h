// A channel's other renditions: smaller ones (`?width=W` on a stream or snapshot) and Ultra
// HDR ones (`?hdr=1`, at the full or a smaller width), each a hub of its own, filled by the
// encoders once per frame for every client of it, and only while someone watches it or asks
// for a snapshot. At most kMaxRenditions at a time: each costs an encode per frame (640 wide
// from 1080p: about 2.4 ms against the full frame's 3.5 ms encode, most of it the scaling; an
// HDR one the gain map, about 8 ms, made once for all of them), so clients asking for many
// can cost the box at most about that many encodes more.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "base/error.h"
#include "pipeline/frame_hub.h"

namespace hdrcast {

constexpr int kMaxRenditions = 4;
constexpr int kMinRenditionWidth = 32;

// What a rendition is: a width (0: the frame's own) and whether it carries a gain map; or, with
// a box height, exactly box_width x box_height with the picture fitted inside (aspect kept,
// black bars: a playlist's items of another size than the playlist's).
struct RenditionKey {
  int width = 0;
  bool hdr = false;
  int box_height = 0;  // > 0: `width` x `box_height`, letterboxed (SDR only)
  bool operator==(const RenditionKey&) const = default;
};

// A rendition an encoder is to make for the frame at hand.
struct RenditionTarget {
  int slot = -1;
  RenditionKey key;
  uint64_t generation = 0;  // of the slot's key: a publish for an older one is dropped
};

class Renditions {
 public:
  // The slot of `key` (taken if no slot has it and one is free), held until release(slot).
  // An error when every slot holds another key.
  Result<int> acquire(RenditionKey key);
  void release(int slot);
  FrameHub& hub(int slot) { return slots_[size_t(slot)].hub; }
  // Streams attached to any rendition (they keep the channel running as its own do).
  int watchers() const;
  int64_t demand() const;  // the sum of the hubs' FrameHub::demand()
  // The renditions the next frame is needed for (clears their one-off requests); their count.
  int needed(std::array<RenditionTarget, kMaxRenditions>& out);
  // Whether an HDR rendition will be needed (a peek: clears nothing), so the frame's gain map
  // is made only then.
  bool hdr_wanted() const;
  // Whether a stream or snapshot holds any rendition now (they are made from the mapped frame,
  // so the frame cache stands aside).
  bool in_use() const;
  // `frame` as the slot's newest, unless the slot went to another key since needed().
  void publish(const RenditionTarget& target, std::shared_ptr<EncodedFrame> frame);
  std::vector<RenditionKey> keys() const;  // renditions some stream or snapshot holds now
  void clear();                            // every hub lets go of its frame (the channel stopped)
  void stop();                             // every hub stops (the service stops)

 private:
  struct Slot {
    bool taken = false;  // has a key (kept after its last user, until another key needs it)
    RenditionKey key;
    int users = 0;
    uint64_t generation = 0;
    FrameHub hub;
  };
  mutable std::mutex mutex_;  // guards taken, key, users and generation
  std::array<Slot, kMaxRenditions> slots_;
};

}  // namespace hdrcast
