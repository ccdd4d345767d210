// Channel: start and stop of its pipeline under one mutex, its controls replayed at each start,
// and its thumbnails.
#include "channels/channel.h"

#include <spdlog/spdlog.h>

#include "channels/thumbnail.h"
#include "scene/frame_sequence.h"

namespace hdrcast {
namespace {

constexpr int kThumbnailWidth = 320;
constexpr auto kLiveThumbnailAge = std::chrono::seconds(2);

}  // namespace

Channel::Channel(LibraryChannel entry, KernelIsa isa, const std::string& boundary)
    : entry_(std::move(entry)),
      isa_(isa),
      plan_(plan_stages(entry_.scene, entry_.frame_count)),
      parts_(boundary),
      params_(LiveParams::from_scene(entry_.scene)) {
  for (auto& parts : rendition_parts_) parts = std::make_unique<StreamParts>(boundary);
}

Channel::~Channel() {
  stop();
}

bool Channel::running() const {
  std::lock_guard lock(mutex_);
  return pipeline_ != nullptr;
}

Result<void> Channel::start() {
  std::lock_guard lock(mutex_);
  if (pipeline_) return {};
  auto frames = resolve_frames(entry_.scene);
  if (!frames) return frames.error();
  PipelineOptions options;
  options.isa = isa_;
  options.renditions = &renditions_;
  pipeline_ = std::make_unique<Pipeline>(entry_.scene, std::move(*frames), options, hub_, params_);
  if (paused_) pipeline_->pause();
  pipeline_->start();
  ++starts_;
  spdlog::info("channel {}: started ({})", entry_.name, pipeline_->plan().describe());
  return {};
}

void Channel::stop() {
  // Under the lock throughout: once running() is false the threads are gone and the buffers
  // freed. No pipeline thread takes this lock, so the joins cannot wait on it.
  std::lock_guard lock(mutex_);
  if (!pipeline_) return;
  pipeline_->stop();
  pipeline_.reset();
  hub_.clear();
  parts_.clear();
  renditions_.clear();
  for (auto& parts : rendition_parts_) parts->clear();
  {
    std::lock_guard thumbnail_lock(thumbnail_mutex_);
    live_.reset();
  }
  spdlog::info("channel {}: stopped", entry_.name);
}

void Channel::want_stability() {
  std::lock_guard lock(mutex_);
  if (pipeline_) pipeline_->want_stability(kStabilityWanted);
}

void Channel::pause() {
  std::lock_guard lock(mutex_);
  paused_ = true;
  if (pipeline_) pipeline_->pause();
}

void Channel::play() {
  std::lock_guard lock(mutex_);
  paused_ = false;
  if (pipeline_) pipeline_->play();
}

void Channel::seek(int64_t src_frame) {
  std::lock_guard lock(mutex_);
  if (pipeline_) pipeline_->seek(src_frame);
}

PipelineSnapshot Channel::snapshot() const {
  std::lock_guard lock(mutex_);
  if (pipeline_) return pipeline_->snapshot();
  PipelineSnapshot s;
  s.scene = entry_.scene.name;
  s.plan = plan_;
  s.fps = entry_.scene.fps;
  s.paused = paused_;
  s.source_frames = entry_.frame_count;
  s.live = entry_.scene.follow;
  return s;
}

std::vector<TraceRow> Channel::trace(size_t last) const {
  std::lock_guard lock(mutex_);
  return pipeline_ ? pipeline_->trace().last(last) : std::vector<TraceRow>{};
}

int Channel::starts() const {
  std::lock_guard lock(mutex_);
  return starts_;
}

Result<std::shared_ptr<const std::vector<uint8_t>>> Channel::thumbnail() {
  std::lock_guard lock(thumbnail_mutex_);
  const auto now = SteadyClock::now();
  if (viewers() > 0) {
    if (live_ && now - live_made_ < kLiveThumbnailAge) return live_;
    if (const auto frame = hub_.latest()) {
      if (live_ && frame->sequence == live_sequence_) return live_;
      auto small = shrink_jpeg(frame->jpeg, kThumbnailWidth);
      if (!small) return small.error();
      live_ = std::make_shared<const std::vector<uint8_t>>(std::move(*small));
      live_sequence_ = frame->sequence;
      live_made_ = now;
      return live_;
    }
  }
  if (!poster_) {
    auto poster = make_poster();
    if (!poster) return poster.error();
    poster_ = std::move(*poster);
  }
  return poster_;
}

// The middle frame (the first is often a fade from black) through a pipeline of its own:
// unpaced, unpinned, one encoder, played once, with the live parameters. An unreadable middle
// frame falls back to the frames after it.
Result<std::shared_ptr<const std::vector<uint8_t>>> Channel::make_poster() {
  auto frames = resolve_frames(entry_.scene);
  if (!frames) return frames.error();
  frames->erase(frames->begin(), frames->begin() + std::ptrdiff_t(frames->size() / 2));
  Scene scene = entry_.scene;
  scene.loop = false;
  params_.snapshot()->apply_to(scene);
  PipelineOptions options;
  options.isa = isa_;
  options.realtime = false;
  options.max_frames = 1;
  options.encode_always = true;
  options.pin_threads = false;
  options.row_helpers = 0;
  options.encoders = 1;
  std::vector<uint8_t> jpeg;
  options.on_frame = [&jpeg](const EncodedFrame& f, const TraceRow&) {
    if (jpeg.empty()) jpeg = f.jpeg;
  };
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  {
    Pipeline pipeline(scene, std::move(*frames), options, hub, params);
    pipeline.start();
    pipeline.wait();
    pipeline.stop();
  }
  if (jpeg.empty())
    return Error{ErrorCode::corrupt,
                 fmt::format("channel {}: no frame could be read for a poster", entry_.name)};
  auto small = shrink_jpeg(jpeg, kThumbnailWidth);
  if (!small) return small.error();
  return std::make_shared<const std::vector<uint8_t>>(std::move(*small));
}

}  // namespace hdrcast
