// The pipeline's threads: decode, map (key, adaptation, tone map or shade) and encoders, with
// their pools, queues, pacing clock and counters.
#include "pipeline/pipeline.h"

#include <concurrentqueue/blockingconcurrentqueue.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <utility>

#include "envmap/cube_map.h"
#include "envmap/renderer.h"
#include "exposure/exposure_controller.h"
#include "pipeline/jpeg_encoder.h"
#include "pipeline/rate_meter.h"
#include "pipeline/row_team.h"
#include "pipeline/thread_placement.h"
#include "rgbe/decoder.h"
#include "tonemap/effects.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kDecodedSlots = 4;
constexpr int kMappedSlots = 4;
constexpr int kEncodedFrames = 6;
constexpr auto kPoll = std::chrono::milliseconds(50);

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Why a frame failed, as /api/state counts it.
std::string failure_reason(const Error& e, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return "missing";
  if (std::filesystem::file_size(path, ec) == 0 && !ec) return "empty";
  return std::string(to_string(e.code));
}

}  // namespace

struct DecodedSlot {
  int64_t pos = 0;  // output position this frame was decoded for
  int64_t src = 0;  // index into the frame list
  uint64_t generation = 0;
  bool end = false;  // marker: the sequence ended (no loop)
  double decode_ms = 0;
  std::chrono::steady_clock::time_point decode_start;
  FloatImage rgb;  // direct view, and the envmap's key
  RgbeImage rgbe;  // envmap: the environment's texels; direct view: the frame (frames_stay_rgbe)
  bool has_float = true;  // rgb holds the frame (else rgbe alone does)
  RgbeToFloatParams decode;
};

struct MappedSlot {
  Yuv420Image yuv;
  TraceRow row;
  int quality = 85;
  std::chrono::steady_clock::time_point decode_start;  // of the frame's source, for the latency
};

struct Pipeline::Impl {
  Pipeline& owner;
  std::vector<FrameRef> frames;
  PipelineOptions options;
  FrameHub& hub;
  LiveParamsStore& params;
  bool envmap = false, single = false, stay_rgbe = false;

  std::vector<std::unique_ptr<DecodedSlot>> decoded_pool;
  std::vector<std::unique_ptr<MappedSlot>> mapped_pool;
  moodycamel::BlockingConcurrentQueue<DecodedSlot*> free_decoded, full_decoded;
  moodycamel::BlockingConcurrentQueue<MappedSlot*> free_mapped, full_mapped;
  std::vector<std::shared_ptr<EncodedFrame>> encoded_pool;

  std::thread decode_thread, map_thread;
  std::vector<std::thread> encode_threads;
  int encoders = 1;
  // Publishing in order: an encoder that finished frame n before n - 1 was out leaves it
  // here and encodes its next frame; whoever publishes n - 1 publishes n after it. Every
  // frame not yet out holds a mapped slot and output indices have no gaps, so the waiting
  // frames lie within kMappedSlots of next_commit: each has its place at index % kMappedSlots.
  std::mutex commit_mutex;
  struct Waiting {
    MappedSlot* slot = nullptr;
    std::shared_ptr<EncodedFrame> frame;
  };
  std::array<Waiting, kMappedSlots> waiting;
  int64_t next_commit = 0;  // the output index published next
  int64_t sequence = 0;     // EncodedFrame::sequence of the last published JPEG
  int encoders_left = 0;    // the last encoder to finish calls finish()
  std::mutex pool_mutex;    // the choice of a free EncodedFrame
  std::atomic<bool> stopping{false}, started{false}, finished{false};
  std::mutex done_mutex;
  std::condition_variable done_cv;

  // Control, written by the HTTP threads.
  std::atomic<bool> paused{false};
  std::atomic<int64_t> seek_to{-1};
  std::atomic<uint64_t> generation{0};
  std::atomic<bool> resume{false};  // a seek after the end

  // The pacing clock: position p is due at origin + (p - origin_pos) / fps.
  std::mutex clock_mutex;
  Clock::time_point origin;
  int64_t origin_pos = 0;
  Clock::time_point start_time;

  // Counters.
  std::atomic<int64_t> frames_in{0}, frames_out{0}, dropped{0}, encoded{0}, nonfinite{0};
  std::atomic<int64_t> last_src{0}, last_frame{0};
  RateMeter rate_in, rate_out;
  mutable std::mutex failed_mutex;
  std::map<std::string, int64_t> failed;
  std::set<std::pair<int64_t, std::string>> logged;
  std::map<std::string, StageStats> stats;  // fixed keys, created up front
  Scene frame_scene;                        // the map thread's working copy of the scene
  mutable std::mutex exposure_mutex;
  FrameExposure last_exposure;
  double last_out_mean = 0;

  Impl(Pipeline& o, std::vector<FrameRef> f, PipelineOptions opt, FrameHub& h, LiveParamsStore& p)
      : owner(o), frames(std::move(f)), options(std::move(opt)), hub(h), params(p) {
    envmap = owner.scene_.view == ViewKind::envmap;
    stay_rgbe = options.rgbe_frames && frames_stay_rgbe(owner.scene_);
    frame_scene = owner.scene_;
    single = frames.size() == 1;
    for (int i = 0; i < kDecodedSlots; ++i) {
      decoded_pool.push_back(std::make_unique<DecodedSlot>());
      free_decoded.enqueue(decoded_pool.back().get());
    }
    for (int i = 0; i < kMappedSlots; ++i) {
      mapped_pool.push_back(std::make_unique<MappedSlot>());
      free_mapped.enqueue(mapped_pool.back().get());
    }
    encoders = std::thread::hardware_concurrency() >= 2 ? std::clamp(options.encoders, 1, 2) : 1;
    encoders_left = encoders;
    for (int i = 0; i < kEncodedFrames; ++i)
      encoded_pool.push_back(std::make_shared<EncodedFrame>());
    for (const char* s : {"decode", "key", "tonemap", "render", "encode", "frame", "latency"})
      stats[s];
  }

  double period() const { return 1.0 / owner.scene_.fps; }
  Clock::time_point due(int64_t pos) {
    std::lock_guard lock(clock_mutex);
    return origin + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(double(pos - origin_pos) * period()));
  }
  void reset_clock(int64_t pos) {
    std::lock_guard lock(clock_mutex);
    origin = Clock::now();
    origin_pos = pos;
  }
  // A frame more than one period past its time is late (the drop policy).
  bool late(int64_t pos) {
    if (!options.realtime || paused.load()) return false;
    return Clock::now() > due(pos) + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(period()));
  }

  void fail(int64_t src, const std::string& reason, const std::string& message) {
    std::lock_guard lock(failed_mutex);
    ++failed[reason];
    if (logged.size() < 10000 && logged.insert({src, reason}).second)
      spdlog::warn("frame {} skipped ({}): {}", src, reason, message);
  }

  void finish() {
    finished = true;
    std::lock_guard lock(done_mutex);
    done_cv.notify_all();
  }

  // ---- decode ----
  void decode_loop() {
    RgbeDecoder decoder(rgbe_kernels(options.isa));
    const FloatDecodeOptions float_options{};
    double decode_lead = period();  // seconds before its turn a frame's decode starts
    int64_t decoded_since_lead = 0;
    int64_t pos = 0, src = 0;
    uint64_t gen = 0;
    while (!stopping) {
      if (int64_t s = seek_to.exchange(-1); s >= 0) {
        src = s;
        gen = ++generation;
      }
      DecodedSlot* slot = nullptr;
      if (!free_decoded.wait_dequeue_timed(slot, kPoll)) continue;
      const bool at_end = src >= int64_t(frames.size());
      if (at_end && !owner.scene_.loop) {
        slot->end = true;
        slot->generation = gen;
        slot->pos = pos;
        full_decoded.enqueue(slot);
        // Wait for a seek (or the stop) before decoding again.
        while (!stopping && seek_to.load() < 0) std::this_thread::sleep_for(kPoll);
        continue;
      }
      if (at_end) src = 0;
      if (late(pos) && !single) {  // already too late to be shown: skip it undecoded
        ++dropped;
        ++pos;
        ++src;
        free_decoded.enqueue(slot);
        continue;
      }
      // Paced: decode just in time, so the latency from decode start to JPEG out stays short
      // (the pool would let it run 3 frames ahead). The lead is the decode's p99 over the
      // last frames plus 2 ms, at most one period: the frame is ready when its turn comes.
      if (options.realtime && !single && !paused.load()) {
        if (decoded_since_lead++ % 32 == 0) {
          const StageStats::Summary d = stats.at("decode").summary();
          decode_lead = d.count >= 8 ? std::min(period(), d.p99 / 1000.0 + 0.002) : period();
        }
        sleep_until(due(pos) - std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(decode_lead)));
        if (stopping) break;
      }
      const FrameRef& ref = frames[size_t(src)];
      const auto t0 = Clock::now();
      slot->decode_start = t0;
      const bool bytes = envmap || stay_rgbe;
      Result<RgbeHeader> header = bytes ? decoder.decode_file(ref.path, slot->rgbe)
                                        : decoder.decode_file(ref.path, slot->rgb, float_options);
      slot->has_float = !bytes;
      if (header && bytes) {
        slot->decode = rgbe_float_params(*header, float_options);
        // The envmap's key is of the float frame; XYZE needs its conversion to RGB.
        if (envmap || slot->rgbe.format != PixelFormat::rgbe) {
          rgbe_image_to_float(slot->rgbe, slot->decode, decoder.kernels(), slot->rgb);
          slot->has_float = true;
        }
      }
      slot->decode_ms = ms_since(t0);
      if (!header) {
        fail(src, failure_reason(header.error(), ref.path), header.error().message);
        free_decoded.enqueue(slot);
        ++src;
        if (single) {  // nothing else to show: wait, then try again
          for (int i = 0; i < 20 && !stopping; ++i) std::this_thread::sleep_for(kPoll);
          src = 0;
        }
        continue;
      }
      stats.at("decode").record(slot->decode_ms);
      slot->end = false;
      slot->pos = pos++;
      slot->src = src++;
      slot->generation = gen;
      ++frames_in;
      rate_in.tick();
      full_decoded.enqueue(slot);
      if (single) {  // decoded once; the map stage keeps it
        while (!stopping) std::this_thread::sleep_for(kPoll);
        return;
      }
    }
  }

  // Sleeps until `t`, waking early on stop.
  std::mutex sleep_mutex;
  std::condition_variable sleep_cv;
  void sleep_until(Clock::time_point t) {
    std::unique_lock lock(sleep_mutex);
    sleep_cv.wait_until(lock, t, [&] { return stopping.load(); });
  }

  // ---- map ----
  void map_loop() {
    const Scene& base = owner.scene_;
    ExposureController controller(key_kernels(options.isa));
    ToneMapper mapper(tone_kernels(options.isa));
    CubeMapBuilder cube_builder(rgbe_kernels(options.isa));
    CubeMap cube;
    const EnvmapRenderer renderer(base.envmap, shade_kernels(options.isa));
    Bloom bloom;
    FloatImage work;
    // Shares the map stage's rows with the decode core (when there are two cores): what the
    // decode and encode threads leave idle there goes to this frame's key, shading and tone map.
    const int helpers = std::thread::hardware_concurrency() >= 2 ? options.row_helpers : 0;
    std::unique_ptr<RowTeam> team =
        helpers > 0 ? std::make_unique<RowTeam>(helpers, 0, options.pin_threads) : nullptr;
    DecodedSlot* current = nullptr;  // the frame on screen (kept while held)
    bool current_used = false;       // its key and cube are computed
    bool resync = true;              // the next new frame restarts the clock
    bool at_end = false;             // the sequence ended (no loop): the last frame stays
    uint64_t gen = 0;
    int64_t out_index = 0;
    Clock::time_point last_map{};
    const auto period_d =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period()));
    while (!stopping) {
      if (options.max_frames >= 0 && out_index >= options.max_frames) break;
      if (resume.exchange(false)) at_end = false;
      const bool hold = paused.load() || at_end || (single && current);
      if (!hold) {
        DecodedSlot* next = nullptr;
        if (!full_decoded.wait_dequeue_timed(next, kPoll)) continue;
        if (next->generation <
            generation.load()) {  // decoded before a seek: not shown, not counted
          free_decoded.enqueue(next);
          continue;
        }
        if (next->end) {
          free_decoded.enqueue(next);
          if (!options.realtime) break;  // render and soak: the sequence is done
          at_end = true;
          continue;
        }
        if (resync || next->generation != gen) {
          gen = next->generation;
          reset_clock(next->pos);
          resync = false;
        }
        if (late(next->pos)) {
          ++dropped;
          free_decoded.enqueue(next);
          continue;
        }
        if (options.realtime) sleep_until(due(next->pos));
        if (current && !single) free_decoded.enqueue(current);
        current = next;
        current_used = false;
      } else {
        // Held (paused, ended, or a one-frame source): the same frame again at the scene's
        // rate, so adaptation and live changes go on.
        resync = true;
        if (!current) {
          sleep_until(Clock::now() + kPoll);
          continue;
        }
        if (options.realtime) sleep_until(last_map + period_d);
      }
      if (stopping) break;
      MappedSlot* out = nullptr;
      if (options.realtime) {
        if (!free_mapped.try_dequeue(out)) {  // the encoder is behind: drop this output
          ++dropped;
          last_map = Clock::now();
          continue;
        }
      } else {
        while (!stopping && !free_mapped.wait_dequeue_timed(out, kPoll)) {
        }
        if (!out) break;
      }
      const auto now = Clock::now();
      const double dt = !options.realtime || last_map == Clock::time_point{}
                            ? period()
                            : std::chrono::duration<double>(now - last_map).count();
      last_map = now;
      map_frame(*current, !current_used, dt, out_index, controller, mapper, cube_builder, cube,
                renderer, bloom, work, team.get(), *out);
      current_used = true;
      ++out_index;
      full_mapped.enqueue(out);
    }
    if (current) free_decoded.enqueue(current);
    for (int i = 0; i < encoders; ++i)
      full_mapped.enqueue(nullptr);  // tells each encoder to finish
  }

  void map_frame(DecodedSlot& in, bool fresh, double dt, int64_t out_index,
                 ExposureController& controller, ToneMapper& mapper, CubeMapBuilder& cube_builder,
                 CubeMap& cube, const EnvmapRenderer& renderer, Bloom& bloom, FloatImage& work,
                 RowRunner* rows, MappedSlot& out) {
    const auto frame_start = Clock::now();
    // The scene with this frame's live parameters: a copy kept by the map thread, so a frame
    // assigns numbers only and allocates nothing.
    Scene& sc = frame_scene;
    const std::shared_ptr<const LiveParams> live = params.snapshot();
    live->apply_to(sc);
    TraceRow& row = out.row;
    row = TraceRow{};
    row.frame = out_index;
    row.src_frame = int64_t(frames[size_t(in.src)].number);
    row.t = options.realtime ? std::chrono::duration<double>(frame_start - start_time).count()
                             : double(out_index) * period();
    row.decode_ms = fresh ? in.decode_ms : 0;
    auto t0 = Clock::now();
    const bool from_rgbe = !envmap && !in.has_float;
    const FrameExposure fe = from_rgbe ? controller.advance(in.rgbe, in.decode, dt, sc, fresh, rows)
                                       : controller.advance(in.rgb, dt, sc, fresh, rows);
    row.key_ms = sc.adaptation.mode == AdaptMode::none || !fresh ? 0 : ms_since(t0);
    if (row.key_ms > 0) stats.at("key").record(row.key_ms);
    const FloatImage* image = &in.rgb;
    if (envmap) {
      t0 = Clock::now();
      if (fresh)
        cube_builder.build(in.rgbe, sc.envmap.face_size, in.decode,
                           sc.envmap.mode == ShaderMode::exact, cube);
      renderer.render(cube, row.t, work, rows);
      image = &work;
      row.render_ms = ms_since(t0);
      stats.at("render").record(row.render_ms);
    }
    t0 = Clock::now();
    ToneSettings tone = envmap ? envmap_tone_settings(sc) : sc.tonemap;
    if (!envmap && (sc.blue_shift || sc.bloom)) {
      if (sc.blue_shift) {
        work = in.rgb;  // the decoded frame stays as decoded (it may be shown again)
        apply_blue_shift(work, fe.adapted);
        image = &work;
      }
      if (sc.bloom) bloom.compute(*image, fe.exposure, *sc.bloom);
    }
    const ToneKernelParams tone_params = tone_kernel_params(tone, fe.adapted, tone.srgb);
    if (from_rgbe)
      mapper.to_yuv420(in.rgbe, in.decode, tone_params, out.yuv, rows);
    else
      mapper.to_yuv420(*image, tone_params, out.yuv, !envmap && sc.bloom ? &bloom : nullptr, rows);
    row.out_mean = mean_luma(out.yuv);
    row.tonemap_ms = ms_since(t0);
    stats.at("tonemap").record(row.tonemap_ms);
    row.key = fe.key;
    row.target = fe.target;
    row.adapted = fe.adapted;
    row.exposure = fe.exposure;
    for (double v : {row.key, row.target, row.adapted, row.exposure, row.out_mean})
      if (!std::isfinite(v)) ++nonfinite;
    out.quality = sc.quality;
    out.decode_start = fresh ? in.decode_start : frame_start;
    last_src = row.src_frame;
    last_frame = row.frame;
    std::lock_guard lock(exposure_mutex);
    last_exposure = fe;
    last_out_mean = row.out_mean;
  }

  // ---- encode ----
  // A free pooled JPEG buffer (no stream holds it), or a new one when every one is in use.
  std::shared_ptr<EncodedFrame> take_encoded_frame() {
    std::lock_guard lock(pool_mutex);
    for (auto& f : encoded_pool)
      if (f.use_count() == 1) return f;
    return std::make_shared<EncodedFrame>();
  }

  void encode_loop() {
    JpegEncoder encoder;
    while (true) {
      MappedSlot* m = nullptr;
      if (!full_mapped.wait_dequeue_timed(m, kPoll)) continue;
      if (!m) break;
      std::shared_ptr<EncodedFrame> frame;
      if (options.encode_always || hub.frame_needed()) {
        frame = take_encoded_frame();
        const auto t0 = Clock::now();
        if (auto r = encoder.encode(m->yuv, m->quality, frame->jpeg); !r) {
          fail(m->row.src_frame, "encode", r.error().message);
          frame.reset();
        } else {
          m->row.encode_ms = ms_since(t0);
          stats.at("encode").record(m->row.encode_ms);
          frame->frame = m->row.frame;
          frame->width = m->yuv.width;
          frame->height = m->yuv.height;
          ++encoded;
        }
      }
      publish_in_order(*m, std::move(frame));
    }
    std::lock_guard lock(commit_mutex);
    if (--encoders_left == 0) finish();
  }

  // Publishes this frame once the frames before it are out, and then any waiting frames that
  // follow it. Frames are published one at a time, under commit_mutex, in output order.
  void publish_in_order(MappedSlot& m, std::shared_ptr<EncodedFrame> frame) {
    std::lock_guard lock(commit_mutex);
    waiting[size_t(m.row.frame % kMappedSlots)] = Waiting{&m, std::move(frame)};
    while (true) {
      Waiting& next = waiting[size_t(next_commit % kMappedSlots)];
      if (!next.slot) break;
      Waiting w = std::exchange(next, Waiting{});
      publish(*w.slot, std::move(w.frame));
    }
  }

  // Traces, publishes and counts the frame next in order (commit_mutex held).
  void publish(MappedSlot& m, std::shared_ptr<EncodedFrame> frame) {
    stats.at("frame").record(m.row.decode_ms + m.row.key_ms + m.row.tonemap_ms + m.row.render_ms +
                             m.row.encode_ms);
    owner.trace_.add(m.row);
    if (frame) {
      frame->sequence = ++sequence;
      hub.publish(frame);
      stats.at("latency").record(ms_since(m.decode_start));
    }
    if (options.on_frame) options.on_frame(frame ? *frame : EncodedFrame{}, m.row);
    ++frames_out;
    rate_out.tick();
    free_mapped.enqueue(&m);
    ++next_commit;
  }
};

Pipeline::Pipeline(Scene scene, std::vector<FrameRef> frames, PipelineOptions options,
                   FrameHub& hub, LiveParamsStore& params)
    : scene_(std::move(scene)), plan_(plan_stages(scene_, frames.size())) {
  impl_ = std::make_unique<Impl>(*this, std::move(frames), std::move(options), hub, params);
}

Pipeline::~Pipeline() {
  stop();
}

void Pipeline::start() {
  Impl& m = *impl_;
  if (m.started.exchange(true)) return;
  m.reset_clock(0);
  m.start_time = Clock::now();
  m.decode_thread = std::thread([&m] { m.decode_loop(); });
  m.map_thread = std::thread([&m] { m.map_loop(); });
  name_and_pin(m.decode_thread, "hdrcast-decode", 0, m.options.pin_threads);
  name_and_pin(m.map_thread, "hdrcast-map", 1, m.options.pin_threads);
  for (int i = 0; i < m.encoders; ++i) {
    m.encode_threads.emplace_back([&m] { m.encode_loop(); });
    // The first beside the decoder, the second beside the map thread.
    name_and_pin(m.encode_threads.back(), i == 0 ? "hdrcast-encode" : "hdrcast-encode2", i % 2,
                 m.options.pin_threads);
  }
}

void Pipeline::stop() {
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.sleep_mutex);
    m.stopping = true;
  }
  m.sleep_cv.notify_all();
  if (m.map_thread.joinable()) m.map_thread.join();
  for (auto& t : m.encode_threads)
    if (t.joinable()) t.join();
  if (m.decode_thread.joinable()) m.decode_thread.join();
  m.finish();
}

void Pipeline::wait() {
  Impl& m = *impl_;
  std::unique_lock lock(m.done_mutex);
  m.done_cv.wait(lock, [&] { return m.finished.load(); });
}

void Pipeline::pause() {
  impl_->paused = true;
}
void Pipeline::play() {
  impl_->paused = false;
}
void Pipeline::seek(int64_t src_frame) {
  Impl& m = *impl_;
  const int64_t n = int64_t(m.frames.size());
  m.seek_to = std::clamp<int64_t>(src_frame, 0, n - 1);
  m.resume = true;
}

PipelineSnapshot Pipeline::snapshot() const {
  const Impl& m = *impl_;
  PipelineSnapshot s;
  s.scene = scene_.name;
  s.plan = plan_;
  s.frame = m.last_frame;
  s.src_frame = m.last_src;
  s.frames_in = m.frames_in;
  s.frames_out = m.frames_out;
  s.dropped = m.dropped;
  s.encoded = m.encoded;
  s.fps = scene_.fps;
  s.fps_in = m.rate_in.per_second();
  s.fps_out = m.rate_out.per_second();
  s.paused = m.paused;
  s.finished = m.finished;
  s.source_frames = m.frames.size();
  s.nonfinite = m.nonfinite;
  {
    std::lock_guard lock(m.exposure_mutex);
    s.key = m.last_exposure.key;
    s.target = m.last_exposure.target;
    s.adapted = m.last_exposure.adapted;
    s.exposure = m.last_exposure.exposure;
    s.out_mean = m.last_out_mean;
  }
  {
    std::lock_guard lock(m.failed_mutex);
    s.failed = m.failed;
  }
  for (const auto& [name, st] : m.stats) s.stages[name] = st.summary();
  return s;
}

}  // namespace hdrcast
