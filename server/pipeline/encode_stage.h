// An encode stage (threads hdrcast-encode, hdrcast-encode2): takes the next mapped frame,
// encodes it to JPEG while anyone watches (or always, for render and soak) into a pooled
// buffer, and hands it to the in-order publisher.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "pipeline/in_order_publisher.h"
#include "pipeline/jpeg_encoder.h"
#include "pipeline/pipeline_state.h"

namespace hdrcast {

// The JPEG buffers the encoders share: kEncodedFrames reused once no stream holds them.
class EncodedFramePool {
 public:
  EncodedFramePool();
  // A buffer no stream holds, or a new one when every one is in use.
  std::shared_ptr<EncodedFrame> take();

 private:
  std::mutex mutex_;  // two encoders never take the same
  std::vector<std::shared_ptr<EncodedFrame>> frames_;
};

class EncodeStage {
 public:
  EncodeStage(PipelineState& state, EncodedFramePool& pool, InOrderPublisher& publisher);
  void run();  // until the map stage's end marker

 private:
  PipelineState& s_;
  EncodedFramePool& pool_;
  InOrderPublisher& publisher_;
  JpegEncoder encoder_;
};

}  // namespace hdrcast
