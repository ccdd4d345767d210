// InOrderPublisher: frames out one at a time, in output order.
#include "pipeline/in_order_publisher.h"

#include <utility>

namespace hdrcast {

InOrderPublisher::InOrderPublisher(PipelineState& state, TraceLog& trace)
    : s_(state), trace_(trace), encoders_left_(state.encoders) {}

void InOrderPublisher::done(MappedSlot& m, std::shared_ptr<EncodedFrame> frame,
                            RenditionFrames renditions) {
  std::lock_guard lock(mutex_);
  waiting_[size_t(m.row.frame % kMappedSlots)] =
      Waiting{&m, std::move(frame), std::move(renditions)};
  while (true) {
    Waiting& next = waiting_[size_t(next_ % kMappedSlots)];
    if (!next.slot) break;
    Waiting w = std::exchange(next, Waiting{});
    publish(*w.slot, std::move(w.frame), w.renditions);
  }
}

void InOrderPublisher::publish(MappedSlot& m, std::shared_ptr<EncodedFrame> frame,
                               RenditionFrames& renditions) {
  s_.timings[Timing::frame].record(m.row.decode_ms + m.row.key_ms + m.row.tonemap_ms +
                                   m.row.render_ms + m.row.encode_ms);
  trace_.add(m.row);
  if (frame) {
    frame->sequence = s_.hub.next_sequence();
    s_.hub.publish(frame);
    s_.timings[Timing::latency].record(ms_since(m.decode_start));
  } else {
    s_.hub.mark_stale();  // mapped but not encoded: the hub's frame is no longer the newest
  }
  for (int i = 0; i < renditions.count; ++i)
    s_.options.renditions->publish(renditions.targets[size_t(i)],
                                   std::move(renditions.frames[size_t(i)]));
  if (s_.options.on_frame) s_.options.on_frame(frame ? *frame : EncodedFrame{}, m.row);
  ++s_.output.frames_out;
  s_.output.rate_out.tick();
  s_.mapped.free.enqueue(&m);
  ++next_;
}

void InOrderPublisher::encoder_ended() {
  std::lock_guard lock(mutex_);
  if (--encoders_left_ == 0) s_.end.finish();
}

}  // namespace hdrcast
