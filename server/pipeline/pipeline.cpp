// The pipeline's wiring: the shared state, one thread per stage (decode, map, two encoders),
// their placement on the cores, and the controls and snapshot the HTTP side uses.
#include "pipeline/pipeline.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "pipeline/decode_stage.h"
#include "pipeline/encode_stage.h"
#include "pipeline/folder_watch.h"
#include "pipeline/in_order_publisher.h"
#include "pipeline/map_stage.h"
#include "pipeline/pipeline_state.h"
#include "pipeline/thread_placement.h"

namespace hdrcast {

struct Pipeline::Impl {
  PipelineState state;
  EncodedFramePool encoded;
  InOrderPublisher publisher;
  std::atomic<bool> started{false};
  std::thread decode_thread, map_thread;
  FolderWatch watch;  // a followed folder's
  std::vector<std::thread> encode_threads;

  Impl(const Scene& scene, std::vector<FrameRef> frames, PipelineOptions options, FrameHub& hub,
       LiveParamsStore& params, TraceLog& trace)
      : state(scene, std::move(frames), std::move(options), hub, params), publisher(state, trace) {}
};

Pipeline::Pipeline(Scene scene, std::vector<FrameRef> frames, PipelineOptions options,
                   FrameHub& hub, LiveParamsStore& params)
    : scene_(std::move(scene)), plan_(plan_stages(scene_, frames.size())) {
  impl_ =
      std::make_unique<Impl>(scene_, std::move(frames), std::move(options), hub, params, trace_);
}

Pipeline::~Pipeline() {
  stop();
}

void Pipeline::start() {
  Impl& m = *impl_;
  if (m.started.exchange(true)) return;
  PipelineState& s = m.state;
  s.clock.reset(0);
  s.start_time = Clock::now();
  const bool pin = s.options.pin_threads;
  if (s.live)
    if (auto r = m.watch.start(frames_folder(scene_),
                               [&s](const std::string& name) {
                                 if (s.frames.add_file(name)) {
                                   spdlog::info("followed folder: {} added", name);
                                 } else if (const auto i = s.frames.changed(name)) {
                                   // Written again after a failed read: on from that frame.
                                   spdlog::info("followed folder: {} changed: read again", name);
                                   s.controls.seek(int64_t(*i));
                                 }
                               });
        !r)
      spdlog::warn("{}", r.error().message);
  m.decode_thread = std::thread([&s] { DecodeStage(s).run(); });
  m.map_thread = std::thread([&s] { MapStage(s).run(); });
  name_and_pin(m.decode_thread, "hdrcast-decode", 0, pin);
  name_and_pin(m.map_thread, "hdrcast-map", 1, pin);
  for (int i = 0; i < s.encoders; ++i) {
    // The first beside the decoder, the second beside the map thread. The map stage is the one
    // stage with no buffer to absorb a delay, so the encoder that shares its core yields to it
    // (kBesideMapNice): that encoder then takes its share of frames from the map thread's idle
    // time, while the other core's encoder takes the rest.
    const bool beside_map = pins_threads(pin) && i % 2 == 1;
    m.encode_threads.emplace_back([&m, beside_map] {
      if (beside_map) lower_own_priority(kBesideMapNice);
      EncodeStage(m.state, m.encoded, m.publisher).run();
    });
    name_and_pin(m.encode_threads.back(), i == 0 ? "hdrcast-encode" : "hdrcast-encode2", i % 2,
                 pin);
  }
}

void Pipeline::stop() {
  Impl& m = *impl_;
  m.state.stop.stop();
  m.watch.stop();
  if (m.map_thread.joinable()) m.map_thread.join();
  for (auto& t : m.encode_threads)
    if (t.joinable()) t.join();
  if (m.decode_thread.joinable()) m.decode_thread.join();
  m.state.end.finish();
}

void Pipeline::wait() {
  impl_->state.end.wait();
}

bool Pipeline::wait_for(std::chrono::milliseconds timeout) {
  return impl_->state.end.wait_for(timeout);
}

void Pipeline::pause() {
  impl_->state.controls.set_paused(true);
}
void Pipeline::play() {
  impl_->state.controls.set_paused(false);
}
void Pipeline::want_stability(double seconds) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(seconds));
  impl_->state.controls.want_stability_until(until);
}

void Pipeline::seek(int64_t src_frame) {
  PipelineState& s = impl_->state;
  const int64_t n = int64_t(s.frames.size());
  if (n == 0) return;  // a followed folder with no frame yet
  s.controls.seek(std::clamp<int64_t>(src_frame, 0, n - 1));
}

std::string no_frame_read_message(const std::string& scene,
                                  const std::optional<FrameFailure>& last) {
  return fmt::format("no frame of {} could be read{}", scene,
                     last ? fmt::format(" (the last: {})", last->message) : "");
}

std::string no_frame_read_message(const PipelineSnapshot& s) {
  return no_frame_read_message(s.scene, s.last_failure);
}

std::optional<FrameFailure> Pipeline::unreadable() const {
  const PipelineState& m = impl_->state;
  return m.decode.unreadable ? m.failures.last() : std::nullopt;
}

PipelineSnapshot Pipeline::snapshot() const {
  const PipelineState& m = impl_->state;
  PipelineSnapshot s;
  s.scene = scene_.name;
  s.plan = plan_;
  s.tone_path = std::string(to_string(m.tone_path));
  s.rgbe_frames = m.stay_rgbe;
  const FrameFormat format = m.frame_format();
  s.frame_format = std::string(to_string(format));
  s.frame_form = format == FrameFormat::rgbe && (m.stay_rgbe || m.envmap) ? "rgbe" : "float";
  s.frame_samples = to_string(StoredSamples(m.decode.stored_samples.load()));
  s.frame = m.map.last_frame;
  s.src_frame = m.map.last_src;
  s.frames_in = m.decode.frames_in;
  s.frames_out = m.output.frames_out;
  s.dropped = m.decode.skipped_late + m.map.dropped_late + m.map.dropped_busy;
  s.unchanged = m.map.unchanged;
  if (m.cache) {
    const FrameCache::Counts c = m.cache->counts();
    s.cache_hits = c.hits;
    s.cache_misses = c.misses;
    s.cache_entries = c.entries;
    s.cache_bytes = c.bytes;
    s.cache_capacity = c.capacity;
    s.cache_decodes_left = m.decode.left_to_cache;
  }
  s.encoded = m.output.encoded;
  s.fps = scene_.fps;
  s.fps_in = m.decode.rate_in.per_second();
  s.fps_out = m.output.rate_out.per_second();
  s.paused = m.controls.paused();
  s.finished = m.end.finished();
  s.source_frames = m.frames.size();
  s.live = m.live;
  s.nonfinite = m.map.nonfinite;
  const auto [exposure, out_mean] = m.map.last_exposure();
  s.key = exposure.key;
  s.target = exposure.target;
  s.adapted = exposure.adapted;
  s.exposure = exposure.exposure;
  s.out_mean = out_mean;
  s.failed = m.failures.counts();
  s.unreadable = m.decode.unreadable;
  s.last_failure = m.failures.last();
  for (Timing t : kTimings) s.stages[std::string(to_string(t))] = m.timings[t].summary();
  return s;
}

}  // namespace hdrcast
