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
      renderer_(state.scene.envmap, shade_kernels(state.options.isa)),
      frame_scene_(state.scene) {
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
  const bool wanted = now.time_since_epoch().count() < s_.stability_until.load();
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
  uint64_t gen = 0;
  int64_t out_index = 0;
  Clock::time_point last_map{};
  while (!s_.stop.stopped()) {
    if (s_.options.max_frames >= 0 && out_index >= s_.options.max_frames) break;
    if (s_.resume.exchange(false)) at_end = false;
    // Paused before the first frame came, the first is still shown (then held): a viewer of a
    // channel paused at its start sees a picture.
    // At the end, a frame decoded after it (a seek, a followed folder's new or rewritten
    // frame) ends the hold, whether or not its `resume` came before the end marker.
    const bool ended = at_end && s_.decoded.full.size_approx() == 0;
    const bool hold = (s_.paused.load() && current) || ended || (s_.single && current);
    if (!hold) {
      DecodedSlot* next = nullptr;
      if (!s_.decoded.full.wait_dequeue_timed(next, kPoll)) continue;
      if (next->generation < s_.generation.load()) {  // decoded before a seek: not shown
        s_.decoded.free.enqueue(next);
        continue;
      }
      if (next->end) {
        s_.decoded.free.enqueue(next);
        // Render and soak: the sequence is done; so is any run that gave up on its frames.
        if (!realtime || (s_.options.end_when_unreadable && s_.unreadable)) break;
        at_end = true;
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
        ++s_.dropped;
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
        ++s_.dropped;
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
      ++s_.unchanged;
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
  const auto frame_start = Clock::now();
  out.unix_time = unix_seconds();
  update_stability(frame_start);
  Scene& sc = frame_scene_;
  s_.params.snapshot()->apply_to(sc);
  RowRunner* rows = team_.get();
  TraceRow& row = out.row;
  row = TraceRow{};
  row.frame = out_index;
  row.src_frame = int64_t(s_.frames.at(size_t(in.src)).number);
  row.t = s_.options.realtime ? std::chrono::duration<double>(frame_start - s_.start_time).count()
                              : double(out_index) * s_.period();
  row.decode_ms = fresh ? in.decode_ms : 0;
  auto t0 = Clock::now();
  const bool from_rgbe = !s_.envmap && !in.has_float;
  const FrameExposure fe = from_rgbe ? controller_.advance(in.rgbe, in.decode, dt, sc, fresh, rows)
                                     : controller_.advance(in.rgb, dt, sc, fresh, rows);
  row.key_ms = sc.adaptation.mode == AdaptMode::none || !fresh ? 0 : ms_since(t0);
  if (row.key_ms > 0) s_.timings[Timing::key].record(row.key_ms);
  ToneSettings tone = s_.envmap ? envmap_tone_settings(sc) : sc.tonemap;
  const ToneKernelParams tone_params = tone_kernel_params(tone, fe.adapted, tone.srgb);
  // The gain map only for a file written as Ultra HDR or while a client wants an HDR rendition.
  const bool gain_map =
      s_.options.hdr || (s_.options.renditions && s_.options.renditions->hdr_wanted());
  if (!s_.envmap) {  // an envmap scene's camera moves: its output changes every frame
    const int64_t demand = s_.demand();
    const OutputInputs inputs{.frame = &in,
                              .src = in.src,
                              .generation = in.generation,
                              .exposure = tone_params.exposure,
                              .white = tone_params.white,
                              .mirror = tone_params.mirror,
                              .srgb = tone_params.srgb,
                              .input_scale_log2 = tone_params.input_scale_log2,
                              .effect_exposure = sc.bloom ? fe.exposure : 0.0,
                              .effect_adapted = sc.blue_shift ? fe.adapted : 0.0,
                              .bloom = sc.bloom.has_value(),
                              .blue_shift = sc.blue_shift,
                              .bloom_threshold = sc.bloom ? sc.bloom->threshold : 0.0,
                              .bloom_offset = sc.bloom ? sc.bloom->offset : 0.0,
                              .bloom_strength = sc.bloom ? sc.bloom->strength : 0.0,
                              .quality = sc.quality,
                              .gain_map = gain_map,
                              .hdr_max_stops = gain_map ? sc.hdr_max_stops : 0.0};
    const bool same = held && !fresh && inputs == last_inputs_ && demand == last_demand_;
    last_inputs_ = inputs;
    last_demand_ = demand;
    if (same) return false;
  }
  const FloatImage* image = &in.rgb;
  if (s_.envmap) {
    t0 = Clock::now();
    if (fresh)
      cube_builder_.build(in.rgbe, sc.envmap.face_size, in.decode,
                          sc.envmap.mode == ShaderMode::exact, cube_);
    renderer_.render(cube_, row.t, work_, rows);
    image = &work_;
    row.render_ms = ms_since(t0);
    s_.timings[Timing::render].record(row.render_ms);
  }
  t0 = Clock::now();
  if (!s_.envmap && (sc.blue_shift || sc.bloom)) {
    if (sc.blue_shift) {
      work_ = in.rgb;  // the decoded frame stays as decoded (it may be shown again)
      apply_blue_shift(work_, fe.adapted);
      image = &work_;
    }
    if (sc.bloom) bloom_.compute(*image, fe.exposure, *sc.bloom);
  }
  const Bloom* bloom = !s_.envmap && sc.bloom ? &bloom_ : nullptr;
  out.is_rgbx = s_.tone_path == TonePath::rgbx_turbojpeg && !bloom;
  out.width = from_rgbe ? in.rgbe.width : image->width;
  out.height = from_rgbe ? in.rgbe.height : image->height;
  if (out.is_rgbx) {
    if (from_rgbe)
      mapper_.to_rgbx(in.rgbe, in.decode, tone_params, out.rgbx, rows);
    else
      mapper_.to_rgbx(*image, tone_params, out.rgbx, nullptr, rows);
    if (!stability_) row.out_mean = mean_luma_rgbx(out.rgbx.data(), out.width, out.height);
  } else {
    if (from_rgbe)
      mapper_.to_yuv420(in.rgbe, in.decode, tone_params, out.yuv, rows);
    else
      mapper_.to_yuv420(*image, tone_params, out.yuv, bloom, rows);
    if (!stability_) row.out_mean = mean_luma(out.yuv);
  }
  row.tonemap_ms = ms_since(t0);
  s_.timings[Timing::tonemap].record(row.tonemap_ms);
  out.has_gain_map = gain_map;
  if (gain_map) {
    t0 = Clock::now();
    GainMapSettings settings = s_.options.hdr.value_or(GainMapSettings{});
    settings.max_stops = sc.hdr_max_stops;
    if (from_rgbe)
      make_gain_map(in.rgbe, in.decode, rgbe_kernels(s_.options.isa), tone_params, settings,
                    out.gain_map, rows);
    else
      make_gain_map(*image, tone_params, settings, out.gain_map, rows);
    s_.timings[Timing::gain_map].record(ms_since(t0));
  }
  if (stability_) {
    SourceFrame source;
    if (from_rgbe) {
      source.rgbe = &in.rgbe;
      source.decode = in.decode;
    } else {
      source.rgb = image;
    }
    DisplayFrame shown{out.is_rgbx ? nullptr : out.yuv.y.data(),
                       out.is_rgbx ? out.rgbx.data() : nullptr, out.width, out.height};
    const StabilityRow st = stability_->add(fe.key, source, shown);
    row.out_mean = st.out_mean;  // from the same histogram, the same value as mean_luma's
    row.out_log2_mean = st.out_log2_mean;
    row.incoherence = st.incoherence >= 0 ? st.incoherence : double(NAN);
    row.local_incoherence = st.local_incoherence >= 0 ? st.local_incoherence : double(NAN);
  }
  row.key = fe.key;
  row.target = fe.target;
  row.adapted = fe.adapted;
  row.exposure = fe.exposure;
  for (double v : {row.key, row.target, row.adapted, row.exposure, row.out_mean})
    if (!std::isfinite(v)) ++s_.nonfinite;
  out.quality = sc.quality;
  out.decode_start = fresh ? in.decode_start : frame_start;
  s_.last_src = row.src_frame;
  s_.last_frame = row.frame;
  s_.set_last_exposure(fe, row.out_mean);
  return true;
}

}  // namespace hdrcast
