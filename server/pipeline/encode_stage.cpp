// The encode stage and the pool of JPEG buffers.
#include "pipeline/encode_stage.h"

namespace hdrcast {

EncodedFramePool::EncodedFramePool() {
  for (int i = 0; i < kEncodedFrames; ++i) frames_.push_back(std::make_shared<EncodedFrame>());
}

std::shared_ptr<EncodedFrame> EncodedFramePool::take() {
  std::lock_guard lock(mutex_);
  for (auto& f : frames_)
    if (f.use_count() == 1) return f;
  return std::make_shared<EncodedFrame>();
}

EncodeStage::EncodeStage(PipelineState& state, EncodedFramePool& pool, InOrderPublisher& publisher)
    : s_(state), pool_(pool), publisher_(publisher) {}

void EncodeStage::run() {
  while (true) {
    MappedSlot* m = nullptr;
    if (!s_.mapped.full.wait_dequeue_timed(m, kPoll)) continue;
    if (!m) break;
    std::shared_ptr<EncodedFrame> frame;
    if (s_.options.encode_always || s_.hub.frame_needed()) {
      frame = pool_.take();
      const auto t0 = Clock::now();
      auto r = m->is_rgbx ? encoder_.encode_rgbx(m->rgbx.data(), m->width, m->height, m->quality,
                                                 frame->jpeg)
                          : encoder_.encode(m->yuv, m->quality, frame->jpeg);
      if (!r) {
        s_.fail(m->row.src_frame, "encode", r.error().message);
        frame.reset();
      } else {
        m->row.encode_ms = ms_since(t0);
        s_.timings[Timing::encode].record(m->row.encode_ms);
        frame->frame = m->row.frame;
        frame->width = m->width;
        frame->height = m->height;
        frame->unix_time = m->unix_time;
        ++s_.encoded;
      }
    }
    publisher_.done(*m, std::move(frame));
  }
  publisher_.encoder_ended();
}

}  // namespace hdrcast
