// The map stage: when each frame is shown, held or dropped, and how it is mapped.
#include "pipeline/map_stage.h"

#include <cmath>
#include <thread>

#include "pipeline/renditions.h"

namespace hdrcast {

MapStage::MapStage(PipelineState& state)
    : s_(state),
      controller_(key_kernels(state.options.isa)),
      mapper_(tone_kernels(state.options.isa)),
      cube_builder_(rgbe_kernels(state.options.isa)),
      renderer_(state.scene.envmap, envmap_kernels(state.options.isa)),
      frame_scene_(state.scene),
      exact_key_(key_kernels(state.options.isa)),
      late_decoder_(state) {
  const int helpers = std::thread::hardware_concurrency() >= 2 ? s_.options.row_helpers : 0;
  if (helpers > 0) team_ = std::make_unique<RowTeam>(helpers, 0, s_.options.pin_threads);
  if (s_.options.stability) start_stability();
}

void MapStage::start_stability() {
  const KeyLumParams weights;
  stability_ = std::make_unique<StabilityMeter>(s_.scene.key.delta, weights.weights);
  controller_.measure_key_always(true);
}

void MapStage::update_stability(Clock::time_point now) {
  if (s_.options.stability) return;  // always on
  const bool wanted = s_.controls.stability_wanted(now);
  if (wanted && !stability_) start_stability();
  if (!wanted && stability_) {  // nobody asks any more: the frames stop paying for it
    stability_.reset();
    controller_.measure_key_always(false);
  }
}

void MapStage::run() {
  const bool realtime = s_.options.realtime;
  DecodedSlot* current = nullptr;  // the frame on screen (kept while held)
  bool current_used = false;       // its key and cube are computed
  bool resync = true;              // the next new frame restarts the clock
  bool at_end = false;             // the sequence ended (no loop): the last frame stays
  uint64_t end_gen = 0;            // the generation that ended
  uint64_t gen = 0;
  int64_t out_index = 0;
  Clock::time_point last_map{};
  while (!s_.stop.stopped()) {
    if (s_.options.max_frames >= 0 && out_index >= s_.options.max_frames) break;
    if (at_end && s_.decode.generation.load() != end_gen) at_end = false;  // a seek, a new frame
    // Paused before the first frame came, the first is still shown (then held): a viewer of a
    // channel paused at its start sees a picture.
    // At the end, a frame decoded after it (a seek, a followed folder's new or rewritten
    // frame) ends the hold, whether or not its generation rose before the end marker.
    const bool ended = at_end && s_.decoded.full.size_approx() == 0;
    const bool hold = (s_.controls.paused() && current) || ended || (s_.single && current);
    if (!hold) {
      DecodedSlot* next = nullptr;
      if (!s_.decoded.full.wait_dequeue_timed(next, kPoll)) continue;
      if (next->generation < s_.decode.generation.load()) {  // decoded before a seek: not shown
        s_.decoded.free.enqueue(next);
        continue;
      }
      if (next->end) {
        s_.decoded.free.enqueue(next);
        // Render and soak: the sequence is done; so is any run that gave up on its frames.
        if (!realtime || (s_.options.end_when_unreadable && s_.decode.unreadable)) break;
        at_end = true;
        end_gen = next->generation;
        continue;
      }
      at_end = false;
      if (resync || next->generation != gen) {
        gen = next->generation;
        s_.clock.reset(next->pos);
        resync = false;
      }
      // A late frame is dropped only for a newer one already decoded: an overloaded machine
      // shows the newest frame it has, late, rather than drop every frame and show none.
      if (s_.late(next->pos) && s_.decoded.full.size_approx() > 0) {
        ++s_.map.dropped_late;
        s_.decoded.free.enqueue(next);
        continue;
      }
      if (realtime) s_.stop.sleep_until(s_.clock.due(next->pos));
      if (current && !s_.single) s_.decoded.free.enqueue(current);
      current = next;
      current_used = false;
    } else {
      // Held (paused, ended, or a one-frame source): the same frame again at the scene's
      // rate, so adaptation and live changes go on.
      resync = true;
      if (!current) {
        s_.stop.sleep_until(Clock::now() + kPoll);
        continue;
      }
      if (realtime) s_.stop.sleep_until(last_map + s_.clock.period_duration());
    }
    if (s_.stop.stopped()) break;
    MappedSlot* out = nullptr;
    if (realtime) {
      if (!s_.mapped.free.try_dequeue(out)) {  // the encoder is behind: drop this output
        ++s_.map.dropped_busy;
        last_map = Clock::now();
        continue;
      }
    } else {
      while (!s_.stop.stopped() && !s_.mapped.free.wait_dequeue_timed(out, kPoll)) {
      }
      if (!out) break;
    }
    const auto now = Clock::now();
    const double dt = !realtime || last_map == Clock::time_point{}
                          ? s_.period()
                          : std::chrono::duration<double>(now - last_map).count();
    last_map = now;
    const bool fresh = !current_used;
    current_used = true;
    if (!map_frame(*current, fresh, hold, dt, out_index, *out)) {
      // Not made: unchanged, or a frame left to the cache that could not be read after all
      // (its failure counted by reason).
      if (!late_decode_failed_) ++s_.map.unchanged;
      s_.mapped.free.enqueue(out);
      continue;
    }
    ++out_index;
    s_.mapped.full.enqueue(out);
  }
  if (current) s_.decoded.free.enqueue(current);
  for (int i = 0; i < s_.encoders; ++i) s_.mapped.full.enqueue(nullptr);  // each encoder ends
}

bool MapStage::map_frame(DecodedSlot& in, bool fresh, bool held, double dt, int64_t out_index,
                         MappedSlot& out) {
  FrameWork f = begin_frame(in, fresh, out_index, out);
  late_decode_failed_ = false;
  // Left undecoded, a frame is adapted to by the key metered on it before, if that is known
  // under the key settings of now; else it is decoded now.
  std::optional<double> kept_key;
  if (!in.decoded && frame_scene_.adaptation.mode != AdaptMode::none) {
    kept_key = s_.cache->key_of(in.src, in.file, frame_scene_.key);
    if (!kept_key && !decoded_now(in, f)) return false;
  }
  adapt(in, fresh, dt, kept_key, f);
  if (!s_.envmap && output_unchanged(in, fresh, held, f)) return false;
  if (from_cache(in, f, out)) {
    finish_row(in, fresh, f, out);
    return true;
  }
  if (!in.decoded && !decoded_now(in, f)) return false;
  const FloatImage& picture = make_picture(in, fresh, f);
  tone_map(in, picture, f, out);
  out.has_gain_map = f.gain_map;
  if (f.gain_map) make_frame_gain_map(in, picture, f, out);
  if (stability_) measure_stability(in, picture, fresh, f, out);
  finish_row(in, fresh, f, out);
  return true;
}

MapStage::FrameWork MapStage::begin_frame(const DecodedSlot& in, bool fresh, int64_t out_index,
                                          MappedSlot& out) {
  FrameWork f;
  f.start = Clock::now();
  out.unix_time = unix_seconds();
  update_stability(f.start);
  s_.params.snapshot()->apply_to(frame_scene_);
  f.from_rgbe = !s_.envmap && !in.has_float;
  // The gain map only for a file written as Ultra HDR or while a client wants an HDR rendition.
  f.gain_map = s_.options.hdr || (s_.options.renditions && s_.options.renditions->hdr_wanted());
  TraceRow& row = out.row;
  row = TraceRow{};
  row.frame = out_index;
  row.src_frame = int64_t(s_.frames.at(size_t(in.src)).number);
  row.t = s_.options.realtime ? std::chrono::duration<double>(f.start - s_.start_time).count()
                              : double(out_index) * s_.period();
  row.decode_ms = fresh ? in.decode_ms : 0;
  f.t = row.t;
  return f;
}

bool MapStage::decoded_now(DecodedSlot& in, FrameWork& f) {
  late_decode_failed_ = !late_decoder_.decode_into(in, in.src);
  if (late_decode_failed_) return false;
  f.from_rgbe = !s_.envmap && !in.has_float;
  return true;
}

void MapStage::adapt(DecodedSlot& in, bool fresh, double dt, std::optional<double> kept_key,
                     FrameWork& f) {
  const Scene& sc = frame_scene_;
  const auto t0 = Clock::now();
  if (!in.decoded) {
    f.exposure = controller_.advance(kept_key.value_or(0.0), dt, sc, fresh);
  } else {
    f.exposure = f.from_rgbe ? controller_.advance(in.rgbe, in.decode, dt, sc, fresh, team_.get())
                             : controller_.advance(in.rgb, dt, sc, fresh, team_.get());
    if (s_.cache && fresh && f.exposure.key > 0)
      s_.cache->note_key(in.src, in.file, sc.key, f.exposure.key);
  }
  f.key_ms = sc.adaptation.mode == AdaptMode::none || !fresh ? 0 : ms_since(t0);
  if (f.key_ms > 0) s_.timings[Timing::key].record(f.key_ms);
  const ToneSettings tone = s_.envmap ? envmap_tone_settings(sc) : sc.tonemap;
  f.tone = tone_kernel_params(tone, f.exposure.adapted, tone.srgb);
}

FrameCacheKey MapStage::output_key(const DecodedSlot& in, const FrameWork& f) const {
  const Scene& sc = frame_scene_;
  return {.src = in.src,
          .file = in.file,
          .tone = f.tone,
          .bloom = sc.bloom,
          .blue_shift = sc.blue_shift,
          .effect_exposure = sc.bloom ? f.exposure.exposure : 0.0,
          .effect_adapted = sc.blue_shift ? f.exposure.adapted : 0.0,
          .quality = sc.quality,
          .gain_map = f.gain_map,
          .hdr_max_stops = f.gain_map ? sc.hdr_max_stops : 0.0};
}

bool MapStage::output_unchanged(const DecodedSlot& in, bool fresh, bool held, const FrameWork& f) {
  const int64_t demand = s_.demand();
  const OutputInputs inputs{.frame = &in, .generation = in.generation, .bytes = output_key(in, f)};
  // Render and soak make every frame they are asked for, the same or not.
  const bool same = !s_.options.encode_always && held && !fresh && inputs == last_inputs_ &&
                    demand == last_demand_;
  last_inputs_ = inputs;
  last_demand_ = demand;
  return same;
}

bool MapStage::from_cache(const DecodedSlot& in, const FrameWork& f, MappedSlot& out) {
  out.cached.reset();
  out.cache_key.reset();
  // The stability measures need the output's pixels; a rendition is made from them too.
  if (!s_.cache || stability_ || (s_.options.renditions && s_.options.renditions->in_use()))
    return false;
  const FrameCacheKey key = output_key(in, f);
  if (auto hit = s_.cache->find(key)) {
    out.width = hit->width;
    out.height = hit->height;
    out.row.out_mean = hit->out_mean;
    out.has_gain_map = false;
    out.cached = std::move(hit);
    return true;
  }
  out.cache_key = key;
  return false;
}

const FloatImage& MapStage::make_picture(DecodedSlot& in, bool fresh, FrameWork& f) {
  const Scene& sc = frame_scene_;
  if (s_.envmap) {  // the environment through the shader, from the camera at this time
    const auto t0 = Clock::now();
    if (fresh)
      cube_builder_.build(in.rgbe, sc.envmap.face_size, in.decode,
                          sc.envmap.mode == EnvmapMode::exact, cube_);
    renderer_.render(cube_, f.t, work_, team_.get());
    f.render_ms = ms_since(t0);
    s_.timings[Timing::render].record(f.render_ms);
    return work_;
  }
  f.tone_start = Clock::now();  // the effects count as tone mapping
  const FloatImage* picture = &in.rgb;
  if (sc.blue_shift) {
    work_ = in.rgb;  // the decoded frame stays as decoded (it may be shown again)
    apply_blue_shift(work_, f.exposure.adapted);
    picture = &work_;
  }
  if (sc.bloom) bloom_.compute(*picture, f.exposure.exposure, *sc.bloom);
  return *picture;
}

void MapStage::tone_map(const DecodedSlot& in, const FloatImage& picture, FrameWork& f,
                        MappedSlot& out) {
  RowRunner* rows = team_.get();
  if (f.tone_start == Clock::time_point{}) f.tone_start = Clock::now();
  const Bloom* bloom = !s_.envmap && frame_scene_.bloom ? &bloom_ : nullptr;
  out.is_rgbx = s_.tone_path == TonePath::rgbx_turbojpeg && !bloom;
  out.width = f.from_rgbe ? in.rgbe.width : picture.width;
  out.height = f.from_rgbe ? in.rgbe.height : picture.height;
  const bool mean_here = !stability_;  // else the stability meter's histogram gives it
  if (out.is_rgbx) {
    if (f.from_rgbe)
      mapper_.to_rgbx(in.rgbe, in.decode, f.tone, out.rgbx, rows);
    else
      mapper_.to_rgbx(picture, f.tone, out.rgbx, nullptr, rows);
    if (mean_here) out.row.out_mean = mean_luma_rgbx(out.rgbx.data(), out.width, out.height);
  } else {
    if (f.from_rgbe)
      mapper_.to_yuv420(in.rgbe, in.decode, f.tone, out.yuv, rows);
    else
      mapper_.to_yuv420(picture, f.tone, out.yuv, bloom, rows);
    if (mean_here) out.row.out_mean = mean_luma(out.yuv);
  }
  f.tonemap_ms = ms_since(f.tone_start);
  s_.timings[Timing::tonemap].record(f.tonemap_ms);
}

void MapStage::make_frame_gain_map(const DecodedSlot& in, const FloatImage& picture,
                                   const FrameWork& f, MappedSlot& out) {
  const auto t0 = Clock::now();
  GainMapSettings settings = s_.options.hdr.value_or(GainMapSettings{});
  settings.max_stops = frame_scene_.hdr_max_stops;
  if (f.from_rgbe)
    make_gain_map(in.rgbe, in.decode, rgbe_kernels(s_.options.isa), f.tone, settings, out.gain_map,
                  team_.get());
  else
    make_gain_map(picture, f.tone, settings, out.gain_map, team_.get());
  s_.timings[Timing::gain_map].record(ms_since(t0));
}

double MapStage::input_log2_mean(const DecodedSlot& in, bool fresh, const FrameWork& f) {
  const KeySettings& k = frame_scene_.key;
  // Robust metering of RGBE bytes falls back to the plain mean (key_meter.h).
  const bool exact = !k.estimated() || (f.from_rgbe && k.subsample == 1);
  if (exact && f.exposure.key > 0) return std::log2(f.exposure.key);
  if (fresh || !std::isfinite(exact_log2_mean_)) {
    KeyOptions o;
    o.delta = k.delta;
    const double key = f.from_rgbe ? exact_key_.measure(in.rgbe, in.decode, o, team_.get())
                                   : exact_key_.measure(in.rgb, o, team_.get());
    exact_log2_mean_ = std::log2(key);
  }
  return exact_log2_mean_;
}

void MapStage::measure_stability(const DecodedSlot& in, const FloatImage& picture, bool fresh,
                                 const FrameWork& f, MappedSlot& out) {
  SourceFrame source;
  if (f.from_rgbe) {
    source.rgbe = &in.rgbe;
    source.decode = in.decode;
  } else {
    source.rgb = &picture;
  }
  const DisplayFrame shown{out.is_rgbx ? nullptr : out.yuv.y.data(),
                           out.is_rgbx ? out.rgbx.data() : nullptr, out.width, out.height};
  const double in_log2 = input_log2_mean(in, fresh, f);
  const StabilityRow st = stability_->add(in_log2, f.exposure.key, source, shown);
  TraceRow& row = out.row;
  row.out_mean = st.out_mean;  // from the same histogram, the same value as mean_luma's
  row.out_log2_mean = st.out_log2_mean;
  row.incoherence = st.incoherence >= 0 ? st.incoherence : double(NAN);
  row.local_incoherence = st.local_incoherence >= 0 ? st.local_incoherence : double(NAN);
  row.in_log2_mean = in_log2;
  row.key_incoherence = st.key_incoherence >= 0 ? st.key_incoherence : double(NAN);
}

void MapStage::finish_row(const DecodedSlot& in, bool fresh, const FrameWork& f, MappedSlot& out) {
  TraceRow& row = out.row;
  row.key_ms = f.key_ms;
  row.render_ms = f.render_ms;
  row.tonemap_ms = f.tonemap_ms;
  row.key = f.exposure.key;
  row.target = f.exposure.target;
  row.adapted = f.exposure.adapted;
  row.exposure = f.exposure.exposure;
  for (double v : {row.key, row.target, row.adapted, row.exposure, row.out_mean})
    if (!std::isfinite(v)) ++s_.map.nonfinite;
  out.quality = frame_scene_.quality;
  out.decode_start = fresh ? in.decode_start : f.start;
  s_.map.last_src = row.src_frame;
  s_.map.last_frame = row.frame;
  s_.map.set_last_exposure(f.exposure, row.out_mean);
}

}  // namespace hdrcast
