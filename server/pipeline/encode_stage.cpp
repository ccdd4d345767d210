// The encode stage and the pool of JPEG buffers.
#include "pipeline/encode_stage.h"

#include <algorithm>
#include <cmath>

#include "gain_map/ultrahdr_file.h"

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
    gain_encoded_ = false;
    // Asked once: a snapshot's request is taken by the asking.
    const bool needed = s_.options.encode_always || s_.hub.frame_needed();
    if (needed && m->cached) {
      frame = pool_.take();  // made before: its bytes again
      frame->jpeg.assign(m->cached->jpeg.begin(), m->cached->jpeg.end());
    } else if (needed) {
      frame = pool_.take();
      const auto t0 = Clock::now();
      auto r = m->is_rgbx ? encoder_.encode_rgbx(m->rgbx.data(), m->width, m->height, m->quality,
                                                 frame->jpeg)
                          : encoder_.encode(m->yuv, m->quality, frame->jpeg);
      if (r && s_.options.hdr) {  // the SDR JPEG becomes the file's primary image
        primary_.swap(frame->jpeg);
        r = wrap_ultrahdr(*m, primary_, frame->jpeg);
      }
      if (!r) {
        s_.failures.fail(m->row.src_frame, "encode", "", r.error().message);
        frame.reset();
      } else {
        m->row.encode_ms = ms_since(t0);
        s_.timings[Timing::encode].record(m->row.encode_ms);
        ++s_.output.encoded;
        if (m->cache_key)
          s_.cache->insert(*m->cache_key, std::make_shared<const CachedFrame>(CachedFrame{
                                              frame->jpeg, m->width, m->height, m->row.out_mean}));
      }
    }
    if (frame) {
      frame->frame = m->row.frame;
      frame->width = m->width;
      frame->height = m->height;
      frame->unix_time = m->unix_time;
    }
    // Renditions reuse the frame's own JPEG only while it is the plain SDR one.
    RenditionFrames renditions = make_renditions(*m, s_.options.hdr ? nullptr : frame.get());
    publisher_.done(*m, std::move(frame), std::move(renditions));
  }
  publisher_.encoder_ended();
}

Result<void> EncodeStage::wrap_ultrahdr(const MappedSlot& m, std::span<const uint8_t> primary,
                                        std::vector<uint8_t>& out) {
  const GainMap& g = m.gain_map;
  if (!gain_encoded_) {
    // The gain map is resolution-free (a decoder scales it to the primary image), so one
    // encode of it serves every Ultra HDR file of the frame.
    if (auto r = encoder_.encode_grey(g.values.data(), g.width, g.height, m.quality, gain_jpeg_);
        !r)
      return r;
    gain_encoded_ = true;
  }
  return assemble_ultrahdr(primary, gain_jpeg_, g.metadata, out);
}

Result<void> EncodeStage::encode_sdr(const MappedSlot& m, int w, int h, std::vector<uint8_t>& out) {
  if (w == m.width && h == m.height)
    return m.is_rgbx ? encoder_.encode_rgbx(m.rgbx.data(), m.width, m.height, m.quality, out)
                     : encoder_.encode(m.yuv, m.quality, out);
  if (m.is_rgbx) {
    small_rgbx_.resize(size_t(w) * size_t(h) * 4);
    resizer_.resize(m.rgbx.data(), m.width, m.height, size_t(m.width) * 4, 4, small_rgbx_.data(), w,
                    h, size_t(w) * 4);
    return encoder_.encode_rgbx(small_rgbx_.data(), w, h, m.quality, out);
  }
  small_yuv_.resize(w, h);
  resizer_.resize(m.yuv, small_yuv_);
  return encoder_.encode(small_yuv_, m.quality, out);
}

Result<void> EncodeStage::encode_boxed(const MappedSlot& m, int w, int h,
                                       std::vector<uint8_t>& out) {
  if (w == m.width && h == m.height) return encode_sdr(m, w, h, out);
  const LetterBox box = letter_box(m.width, m.height, w, h);
  if (m.is_rgbx) {
    small_rgbx_.assign(size_t(w) * size_t(h) * 4, 0);
    const size_t stride = size_t(w) * 4;
    resizer_.resize(m.rgbx.data(), m.width, m.height, size_t(m.width) * 4, 4,
                    small_rgbx_.data() + size_t(box.y) * stride + size_t(box.x) * 4, box.width,
                    box.height, stride);
    return encoder_.encode_rgbx(small_rgbx_.data(), w, h, m.quality, out);
  }
  small_yuv_.resize(w, h);
  std::fill(small_yuv_.y.begin(), small_yuv_.y.end(), uint8_t(0));  // black: Y 0, Cb Cr 128
  std::fill(small_yuv_.u.begin(), small_yuv_.u.end(), uint8_t(128));
  std::fill(small_yuv_.v.begin(), small_yuv_.v.end(), uint8_t(128));
  resizer_.resize(m.yuv.y.data(), m.width, m.height, size_t(m.width), 1,
                  small_yuv_.y.data() + size_t(box.y) * size_t(w) + size_t(box.x), box.width,
                  box.height, size_t(w));
  const int cw = small_yuv_.chroma_width();
  const int fcw = (box.width + 1) / 2, fch = (box.height + 1) / 2;
  const size_t at = size_t(box.y / 2) * size_t(cw) + size_t(box.x / 2);
  resizer_.resize(m.yuv.u.data(), m.yuv.chroma_width(), m.yuv.chroma_height(),
                  size_t(m.yuv.chroma_width()), 1, small_yuv_.u.data() + at, fcw, fch, size_t(cw));
  resizer_.resize(m.yuv.v.data(), m.yuv.chroma_width(), m.yuv.chroma_height(),
                  size_t(m.yuv.chroma_width()), 1, small_yuv_.v.data() + at, fcw, fch, size_t(cw));
  return encoder_.encode(small_yuv_, m.quality, out);
}

RenditionFrames EncodeStage::make_renditions(const MappedSlot& m, const EncodedFrame* full) {
  RenditionFrames made;
  if (!s_.options.renditions) return made;
  Renditions& renditions = *s_.options.renditions;
  std::array<RenditionTarget, kMaxRenditions> targets;
  const int n = renditions.needed(targets);
  for (int i = 0; i < n; ++i) {
    const RenditionTarget& t = targets[size_t(i)];
    if (m.cached || (t.key.hdr && !m.has_gain_map)) {
      // Asked for after this frame was mapped (from the cache, or without its gain map): the
      // next one is made for it.
      renditions.hub(t.slot).want_frame();
      continue;
    }
    const auto t0 = Clock::now();
    // The height follows the aspect ratio; a width past the frame's is the frame's. A box is
    // its own size.
    const bool boxed = t.key.box_height > 0;
    const int w = boxed ? t.key.width : t.key.width > 0 ? std::min(t.key.width, m.width) : m.width;
    const int h = boxed          ? t.key.box_height
                  : w == m.width ? m.height
                                 : std::max(1, int(std::lround(double(m.height) * w / m.width)));
    std::shared_ptr<EncodedFrame> frame = pool_.take();
    Result<void> r;
    if (boxed) {
      r = encode_boxed(m, w, h, frame->jpeg);
    } else if (!t.key.hdr) {
      r = encode_sdr(m, w, h, frame->jpeg);
    } else {
      const bool reuse = full && w == m.width;
      if (!reuse) r = encode_sdr(m, w, h, primary_);
      if (r)
        r = wrap_ultrahdr(m, reuse ? std::span<const uint8_t>(full->jpeg) : primary_, frame->jpeg);
    }
    if (!r) {
      s_.failures.fail(m.row.src_frame, "encode", "", r.error().message);
      continue;
    }
    frame->frame = m.row.frame;
    frame->width = w;
    frame->height = h;
    frame->unix_time = m.unix_time;
    s_.timings[Timing::rendition].record(ms_since(t0));
    made.targets[size_t(made.count)] = t;
    made.frames[size_t(made.count)] = std::move(frame);
    ++made.count;
  }
  return made;
}

}  // namespace hdrcast
