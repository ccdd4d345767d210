// An encode stage (threads hdrcast-encode, hdrcast-encode2): takes the next mapped frame,
// encodes it to JPEG while anyone watches (or always, for render and soak) into a pooled
// buffer, and the smaller renditions clients ask for, and hands them to the in-order
// publisher.
#pragma once

#include <memory>
#include <mutex>
#include <span>
#include <vector>

#include "pipeline/in_order_publisher.h"
#include "pipeline/jpeg_encoder.h"
#include "pipeline/pipeline_state.h"
#include "resize/area_resize.h"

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
  // `primary` with m's gain map as an Ultra HDR file into `out`; the gain map's JPEG is
  // encoded once a frame (gain_encoded_) for every file of it.
  Result<void> wrap_ultrahdr(const MappedSlot& m, std::span<const uint8_t> primary,
                             std::vector<uint8_t>& out);
  // The renditions someone needs of `m`: scaled and encoded into pooled buffers, HDR ones
  // with the frame's gain map (encoded once for all of them). `full` is the frame's own JPEG
  // when it was made (an HDR rendition of the full width reuses it).
  RenditionFrames make_renditions(const MappedSlot& m, const EncodedFrame* full);
  // The SDR picture of `m` at w x h into `out`.
  Result<void> encode_sdr(const MappedSlot& m, int w, int h, std::vector<uint8_t>& out);
  // The frame fitted into w x h (aspect kept, centred, black around it), encoded.
  Result<void> encode_boxed(const MappedSlot& m, int w, int h, std::vector<uint8_t>& out);

  PipelineState& s_;
  EncodedFramePool& pool_;
  InOrderPublisher& publisher_;
  JpegEncoder encoder_;
  AreaResizer resizer_;    // the renditions' scaling, with its weight tables
  Yuv420Image small_yuv_;  // one rendition's planes
  std::vector<uint8_t> small_rgbx_;
  std::vector<uint8_t> primary_, gain_jpeg_;  // an Ultra HDR frame's two images
  bool gain_encoded_ = false;                 // gain_jpeg_ holds this frame's gain map
};

}  // namespace hdrcast
