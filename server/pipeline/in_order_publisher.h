// Publishing in output order while two encoders finish frames in any order. An encoder that
// finished frame n before n - 1 was out leaves it here and encodes its next frame; whoever
// publishes n - 1 publishes n after it. Publishing a frame traces it, hands its JPEG to the
// hub, calls on_frame and counts it, one frame at a time.
#pragma once

#include <array>
#include <memory>
#include <mutex>

#include "pipeline/pipeline_state.h"
#include "pipeline/renditions.h"
#include "pipeline/trace_log.h"

namespace hdrcast {

// The smaller renditions made of one frame, published with it.
struct RenditionFrames {
  int count = 0;
  std::array<RenditionTarget, kMaxRenditions> targets;
  std::array<std::shared_ptr<EncodedFrame>, kMaxRenditions> frames;
};

class InOrderPublisher {
 public:
  InOrderPublisher(PipelineState& state, TraceLog& trace);
  // The frame of `slot` (its JPEG, or null when not encoded) is done.
  void done(MappedSlot& slot, std::shared_ptr<EncodedFrame> frame, RenditionFrames renditions = {});
  // An encoder thread has ended; the last to end finishes the run.
  void encoder_ended();

 private:
  void publish(MappedSlot& slot, std::shared_ptr<EncodedFrame> frame,
               RenditionFrames& renditions);  // mutex_ held

  PipelineState& s_;
  TraceLog& trace_;
  // Every frame not yet out holds a mapped slot and output indices have no gaps, so the
  // waiting frames lie within kMappedSlots of next_: each has its place at index % kMappedSlots.
  struct Waiting {
    MappedSlot* slot = nullptr;
    std::shared_ptr<EncodedFrame> frame;
    RenditionFrames renditions;
  };
  std::mutex mutex_;
  std::array<Waiting, kMappedSlots> waiting_;
  int64_t next_ = 0;  // the output index published next
  int encoders_left_;
};

}  // namespace hdrcast
