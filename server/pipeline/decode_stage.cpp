// The decode stage: pacing of decodes, skips, seeks, the end of a sequence, failures by reason.
#include "pipeline/decode_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include "image_io/float_image_io.h"
#include "rgbe/encode.h"
#include "scene/frame_format.h"

namespace hdrcast {
namespace {

// Why a frame failed, as /api/state counts it.
std::string failure_reason(const Error& e, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return "missing";
  if (std::filesystem::file_size(path, ec) == 0 && !ec) return "empty";
  return std::string(to_string(e.code));
}

}  // namespace

namespace {

DecodeLimits frame_limits(const PipelineOptions& o) {
  DecodeLimits limits;
  limits.max_pixels = std::min(limits.max_pixels, o.max_frame_pixels);
  return limits;
}

// Gives back a buffer that holds more than twice what its frame needs (and over 16 MiB
// more): after a large frame of a mixed-size sequence, the slot keeps no large allocation.
template <class Buffer>
void give_back_excess(Buffer& b) {
  const size_t excess = (b.capacity() - b.size()) * sizeof(typename Buffer::value_type);
  if (b.capacity() > 2 * b.size() && excess > (size_t(16) << 20))
    Buffer(b.begin(), b.end()).swap(b);
}

}  // namespace

DecodeStage::DecodeStage(PipelineState& state)
    : s_(state),
      decoder_(rgbe_kernels(state.options.isa), frame_limits(state.options)),
      lead_(state.period()) {}

void DecodeStage::run() {
  int64_t pos = 0, src = 0, failed_in_row = 0;
  uint64_t gen = 0;
  while (!s_.stop.stopped()) {
    if (const auto seek = s_.controls.take_seek()) {
      src = *seek;
      gen = ++s_.decode.generation;
      s_.clock.reset(pos);  // the frame sought is due now, not late by the time before it
    }
    DecodedSlot* slot = nullptr;
    if (!s_.decoded.free.wait_dequeue_timed(slot, kPoll)) continue;
    const bool at_end = src >= int64_t(s_.frames.size());
    if (at_end && (!s_.scene.loop || s_.live)) {
      slot->end = true;
      slot->generation = gen;
      slot->pos = pos;
      s_.decoded.full.enqueue(slot);
      // Wait for a seek, a new frame of a followed folder, or the stop, before decoding again.
      bool grew = false;
      while (!s_.stop.stopped() && !s_.controls.seek_asked() && !grew) {
        if (s_.live)
          grew = s_.frames.wait_for_more(size_t(src), kPoll);
        else
          std::this_thread::sleep_for(kPoll);
      }
      if (grew) gen = ++s_.decode.generation;  // on from the new frame, due now, as after a seek
      s_.clock.reset(pos);                     // the wait was no lateness
      continue;
    }
    if (at_end) src = 0;
    // Behind (paced and overloaded): while a decoded frame still waits for the map stage, one
    // decoded now would only be dropped behind it, its work taken from other channels. Wait
    // for the map stage to take it, then decode the frame due by then.
    while (s_.options.realtime && !s_.single && !s_.stop.stopped() &&
           s_.decoded.full.size_approx() > 0 && s_.late(pos))
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    if (s_.late(pos) && !s_.single) {  // already too late to be shown: skip it undecoded
      ++s_.decode.skipped_late;
      ++pos;
      ++src;
      s_.decoded.free.enqueue(slot);
      continue;
    }
    if (s_.options.realtime && !s_.single && !s_.controls.paused()) {
      wait_for_turn(pos);
      if (s_.stop.stopped()) break;
    }
    const FrameList::FileStamp file = stamp_of_frame(src);  // once, for both below
    if (left_to_cache(*slot, src, file)) {
      ++s_.decode.left_to_cache;
    } else if (!decode_into(*slot, src, file)) {
      ++src;
      if (++failed_in_row < int64_t(s_.frames.size())) {
        s_.decoded.free.enqueue(slot);
        continue;
      }
      // A whole pass decoded nothing: give up (render, soak, a poster), or wait and try again.
      s_.decode.unreadable = true;
      failed_in_row = 0;
      if (s_.options.end_when_unreadable) {
        slot->end = true;
        slot->generation = gen;
        slot->pos = pos;
        s_.decoded.full.enqueue(slot);
        return;
      }
      s_.decoded.free.enqueue(slot);
      back_off();
      if (s_.single) src = 0;
      s_.clock.reset(pos);  // the wait was no lateness
      continue;
    }
    failed_in_row = 0;
    backoff_ = kFirstBackoff;
    s_.decode.unreadable = false;
    if (slot->decoded) s_.timings[Timing::decode].record(slot->decode_ms);
    slot->end = false;
    slot->pos = pos++;
    slot->src = src++;
    slot->generation = gen;
    if (slot->decoded) ++s_.decode.frames_in;
    s_.decode.rate_in.tick();
    s_.decoded.full.enqueue(slot);
    if (s_.single) {  // decoded once; the map stage keeps it
      while (!s_.stop.stopped()) std::this_thread::sleep_for(kPoll);
      return;
    }
  }
}

// Sleeps for the backoff (ended early by the stop, a seek or a new frame of a followed folder),
// then doubles it up to kUnreadableBackoffMax.
void DecodeStage::back_off() {
  const auto until = Clock::now() + backoff_;
  const size_t listed = s_.frames.size();
  while (!s_.stop.stopped() && !s_.controls.seek_asked() && Clock::now() < until &&
         s_.frames.size() == listed)
    s_.stop.sleep_until(std::min(until, Clock::now() + kPoll));
  backoff_ = std::min<Clock::duration>(backoff_ * 2, kUnreadableBackoffMax);
}

// Decode just in time, so the latency from decode start to JPEG out stays short (the pool
// would let it run 3 frames ahead). The lead is the decode's p99 over the last frames plus
// 2 ms, at most one period: the frame is ready when its turn comes.
void DecodeStage::wait_for_turn(int64_t pos) {
  if (decoded_since_lead_++ % 32 == 0) {
    const StageStats::Summary d = s_.timings[Timing::decode].summary();
    lead_ = d.count >= 8 ? std::min(s_.period(), d.p99 / 1000.0 + 0.002) : s_.period();
  }
  s_.stop.sleep_until(s_.clock.due(pos) - std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(lead_)));
}

FrameList::FileStamp DecodeStage::stamp_of_frame(int64_t src) const {
  return s_.live || s_.cache ? FrameList::stamp_of(s_.frames.at(size_t(src)).path)
                             : FrameList::FileStamp{};
}

bool DecodeStage::left_to_cache(DecodedSlot& slot, int64_t src, const FrameList::FileStamp& now) {
  // A one-frame source is decoded once anyway; the stability measures need every frame.
  if (!s_.cache || s_.single || s_.options.stability || s_.controls.stability_wanted(Clock::now()))
    return false;
  // A fixed exposure keeps its curve (but for a live change); an adaptation's repeats only
  // once it has converged: after a hit.
  const bool key_needed = s_.scene.adaptation.mode != AdaptMode::none;
  if (now.size < 0 || !s_.cache->holds(src, now, key_needed)) return false;
  if (key_needed && !s_.cache->key_of(src, now, s_.scene.key)) return false;
  slot.file = now;
  slot.decoded = false;
  slot.decode_ms = 0;
  slot.decode_start = Clock::now();
  return true;
}

bool DecodeStage::decode_into(DecodedSlot& slot, int64_t src) {
  return decode_into(slot, src, stamp_of_frame(src));
}

bool DecodeStage::decode_into(DecodedSlot& slot, int64_t src, const FrameList::FileStamp& before) {
  const FrameRef ref = s_.frames.at(size_t(src));
  slot.file = before;
  slot.decoded = true;
  const auto t0 = Clock::now();
  slot.decode_start = t0;
  const Result<void> read = frame_format_of(ref.path) == FrameFormat::rgbe
                                ? read_rgbe(slot, ref.path)
                                : read_float(slot, ref.path);
  slot.decode_ms = ms_since(t0);
  give_back_excess(slot.rgbe.bytes);
  give_back_excess(slot.rgb.rgb);
  if (!read) {
    s_.failures.fail(src, failure_reason(read.error(), ref.path), ref.path, read.error().message);
    if (s_.live && s_.frames.note_failed(size_t(src), before))
      s_.controls.seek(src);  // changed while it was read: again, now
    return false;
  }
  return true;
}

Result<void> DecodeStage::read_rgbe(DecodedSlot& slot, const std::string& path) {
  const FloatDecodeOptions float_options{};
  const bool bytes = s_.envmap || s_.stay_rgbe;
  Result<RgbeHeader> header = bytes ? decoder_.decode_file(path, slot.rgbe)
                                    : decoder_.decode_file(path, slot.rgb, float_options);
  if (!header) return header.error();
  slot.has_float = !bytes;
  if (bytes) {
    slot.decode = rgbe_float_params(*header, float_options);
    // The envmap's key is of the float frame; XYZE needs its conversion to RGB.
    if (s_.envmap || slot.rgbe.format != PixelFormat::rgbe) {
      rgbe_image_to_float(slot.rgbe, slot.decode, decoder_.kernels(), slot.rgb);
      slot.has_float = true;
    }
  }
  keep_sequence_size(header->width, header->height);
  return {};
}

// A frame of a float format (OpenEXR, PFM, TIFF), through the float modules: float RGB in
// Rec.709; the envmap's cube map gets RGBE texels made from it.
Result<void> DecodeStage::read_float(DecodedSlot& slot, const std::string& path) {
  FloatReadOptions options;
  options.max_pixels = decoder_.limits().max_pixels;
  options.layer = s_.scene.layer;
  options.kernel = s_.options.isa;
  // As the RGBE decoder refuses by its limits: another size than the sequence's first frame's.
  if (!s_.scene.mixed_sizes) {
    options.sequence_width = decoder_.limits().width;
    options.sequence_height = decoder_.limits().height;
  }
  FloatFrameInfo info;
  if (auto r = read_float_frame(path, options, slot.rgb, &info); !r) return r;
  const StoredSamples stored = info.pixel_type == "half"    ? StoredSamples::half
                               : info.pixel_type == "float" ? StoredSamples::float32
                               : info.pixel_type == "uint"  ? StoredSamples::uint32
                                                            : StoredSamples::none;
  s_.decode.stored_samples = int(stored);
  keep_sequence_size(slot.rgb.width, slot.rgb.height);
  slot.has_float = true;
  slot.decode = RgbeToFloatParams{};
  if (s_.envmap) encode_rgbe_image(slot.rgb, slot.rgbe);
  return {};
}

// The first frame decides the sequence's size: another size is refused from now on.
void DecodeStage::keep_sequence_size(int width, int height) {
  if (s_.scene.mixed_sizes || decoder_.limits().width != 0) return;
  DecodeLimits limits = decoder_.limits();
  limits.width = width;
  limits.height = height;
  decoder_.set_limits(limits);
}

}  // namespace hdrcast
