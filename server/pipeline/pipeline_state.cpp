// PipelineState: the run's inputs resolved from the scene and options (paths, encoders).
#include "pipeline/pipeline_state.h"

#include <algorithm>
#include <thread>

#include "pipeline/renditions.h"

namespace hdrcast {

PipelineState::PipelineState(const Scene& sc, std::vector<FrameRef> f, PipelineOptions o,
                             FrameHub& h, LiveParamsStore& p)
    : scene(sc),
      frames(sc, std::move(f)),
      options(std::move(o)),
      hub(h),
      params(p),
      format(frame_format()),
      envmap(sc.view == ViewKind::envmap),
      single(frames.size() == 1 && !sc.follow),
      stay_rgbe(
          format == FrameFormat::rgbe && frames_stay_rgbe(sc) &&
          (options.rgbe_frames ? *options.rgbe_frames : measured_paths(options.isa).rgbe_frames)),
      tone_path(options.tone_path == TonePath::measured ? measured_paths(options.isa).tone
                                                        : options.tone_path),
      live(sc.follow),
      encoders(std::thread::hardware_concurrency() >= 2 ? std::clamp(options.encoders, 1, 2) : 1),
      cache(
          options.frame_cache_bytes > 0 && !envmap
              ? std::make_unique<FrameCache>(options.frame_cache_bytes, options.frame_cache_budget)
              : nullptr),
      clock(sc.fps) {}

FrameFormat PipelineState::frame_format() const {
  if (frames.size() > 0)
    if (const auto f = frame_format_of(frames.at(0).path)) return *f;
  return frame_format_of(scene.frames).value_or(FrameFormat::rgbe);
}

int64_t PipelineState::demand() const {
  return hub.demand() + (options.renditions ? options.renditions->demand() : 0);
}

}  // namespace hdrcast
