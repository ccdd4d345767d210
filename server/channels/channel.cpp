// Channel: start and stop of its pipeline under one mutex, its controls replayed at each start,
// and its thumbnails.
#include "channels/channel.h"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "base/viewer_text.h"
#include "channels/thumbnail.h"
#include "pipeline/pacing.h"
#include "scene/frame_sequence.h"

namespace hdrcast {
namespace {

constexpr int kThumbnailWidth = 320;
constexpr auto kLiveThumbnailAge = std::chrono::seconds(2);

}  // namespace

Channel::Channel(LibraryScene entry, KernelIsa isa, uint64_t max_frame_pixels,
                 size_t frame_cache_bytes, std::shared_ptr<FrameCacheBudget> frame_cache_budget)
    : entry_(std::move(entry)),
      isa_(isa),
      max_frame_pixels_(max_frame_pixels),
      frame_cache_bytes_(frame_cache_bytes),
      frame_cache_budget_(std::move(frame_cache_budget)),
      plan_(plan_stages(entry_.scene, entry_.frame_count)),
      params_(LiveParams::from_scene(entry_.scene)) {}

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
  if (!frames) {
    set_fault(start_fault_, "start", frames.error());
    return frames.error();
  }
  start_fault_.reset();
  PipelineOptions options;
  options.isa = isa_;
  options.renditions = &renditions_;
  options.max_frame_pixels = max_frame_pixels_;
  options.frame_cache_bytes = frame_cache_bytes_;
  options.frame_cache_budget = frame_cache_budget_;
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
  renditions_.clear();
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

namespace {

// One poster at a time in the process: each is a pipeline of its own, on both cores. (A flag
// under a condition variable rather than a timed mutex, whose timed lock ThreadSanitizer does
// not follow.)
class PosterTurn {
 public:
  bool take(std::chrono::milliseconds within) {
    std::unique_lock lock(mutex_);
    if (!free_.wait_for(lock, within, [&] { return !taken_; })) return false;
    taken_ = true;
    return true;
  }
  void give() {
    {
      std::lock_guard lock(mutex_);
      taken_ = false;
    }
    free_.notify_one();
  }

 private:
  std::mutex mutex_;
  std::condition_variable free_;
  bool taken_ = false;
};

PosterTurn& poster_turn() {
  static PosterTurn turn;
  return turn;
}

constexpr auto kSlice = std::chrono::milliseconds(100);

}  // namespace

void Channel::cancel_poster() {
  poster_cancelled_ = true;
}

void Channel::set_fault(std::optional<Fault>& slot, std::string what, const Error& e,
                        std::string file) {
  if (!slot || slot->message != e.message) spdlog::warn("channel {}: {}", entry_.name, e.message);
  slot = Fault{std::move(what), e.message, std::move(file), unix_seconds()};
}

std::string Channel::viewer_text(const std::string& message) const {
  const Scene& s = entry_.scene;
  return without_folders(message, {frames_folder(s), s.base_dir,
                                   std::filesystem::path(s.source).parent_path().string()});
}

std::optional<Channel::Fault> Channel::fault() const {
  {
    std::lock_guard lock(mutex_);
    if (start_fault_) return start_fault_;
    if (const auto failure = pipeline_ ? pipeline_->unreadable() : std::nullopt)
      return Fault{"frames", no_frame_read_message(entry_.scene.name, failure), failure->file,
                   failure->unix_time};
  }
  std::lock_guard lock(thumbnail_mutex_);
  return poster_fault_;
}

Result<std::shared_ptr<const std::vector<uint8_t>>> Channel::thumbnail() {
  std::unique_lock lock(thumbnail_mutex_);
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
  if (poster_) return poster_;
  if (poster_making_) {  // another request makes it: wait for that one, a while
    const auto until = SteadyClock::now() + kPosterWait;
    while (poster_making_ && !poster_cancelled_ && SteadyClock::now() < until)
      poster_done_.wait_for(lock, kSlice);
    if (poster_) return poster_;
    if (poster_making_)
      return Error{ErrorCode::limit,
                   fmt::format("channel {}: its poster is still being made", entry_.name)};
    return poster_error_;
  }
  if (now < poster_retry_at_) return poster_error_;
  poster_making_ = true;
  lock.unlock();
  Result<std::shared_ptr<const std::vector<uint8_t>>> made =
      Error{ErrorCode::limit,
            fmt::format("channel {}: another poster is being made; try again", entry_.name)};
  bool busy = true;
  std::string poster_file;  // the file that failed, if one did
  for (auto until = SteadyClock::now() + kPosterWait;
       !poster_cancelled_ && SteadyClock::now() < until;)
    if (poster_turn().take(kSlice)) {
      busy = false;
      made = make_poster(poster_file);
      poster_turn().give();
      break;
    }
  lock.lock();
  poster_making_ = false;
  if (made) {
    poster_ = *made;
    poster_fault_.reset();
    poster_backoff_ = kPosterRetry;
  } else if (!busy) {  // waiting for another channel's poster is no fault of this one
    poster_error_ = made.error();
    set_fault(poster_fault_, "poster", made.error(), poster_file);
    poster_retry_at_ = SteadyClock::now() + poster_backoff_;
    poster_backoff_ = std::min<SteadyClock::duration>(poster_backoff_ * 2, std::chrono::minutes(5));
  }
  poster_done_.notify_all();
  if (made) return poster_;
  return made.error();
}

// The middle frame (the first is often a fade from black) through a pipeline of its own:
// unpaced, unpinned, one encoder, played once, with the live parameters. An unreadable middle
// frame falls back to the frames after it.
Result<std::shared_ptr<const std::vector<uint8_t>>> Channel::make_poster(std::string& failed_file) {
  auto frames = resolve_frames(entry_.scene);
  if (!frames) return frames.error();
  frames->erase(frames->begin(), frames->begin() + std::ptrdiff_t(frames->size() / 2));
  Scene scene = entry_.scene;
  scene.loop = false;
  params_.snapshot()->apply_to(scene);
  PipelineOptions options;
  options.isa = isa_;
  options.max_frame_pixels = max_frame_pixels_;
  options.realtime = false;
  options.max_frames = 1;
  options.encode_always = true;
  options.pin_threads = false;
  options.row_helpers = 0;
  options.encoders = 1;
  options.end_when_unreadable = true;
  std::vector<uint8_t> jpeg;
  options.on_frame = [&jpeg](const EncodedFrame& f, const TraceRow&) {
    if (jpeg.empty()) jpeg = f.jpeg;
  };
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  PipelineSnapshot ran;
  bool in_time = true;
  {
    Pipeline pipeline(scene, std::move(*frames), options, hub, params);
    pipeline.start();
    for (const auto until = SteadyClock::now() + kPosterTime;
         !(in_time = pipeline.wait_for(kSlice)) && !poster_cancelled_ &&
         SteadyClock::now() < until;) {
    }
    pipeline.stop();
    ran = pipeline.snapshot();
  }
  if (ran.last_failure) failed_file = ran.last_failure->file;
  if (jpeg.empty() && ran.unreadable)
    return Error{ErrorCode::corrupt, fmt::format("poster: {}", no_frame_read_message(ran))};
  if (jpeg.empty())
    return Error{ErrorCode::corrupt,
                 fmt::format("poster: no frame could be made into one{}",
                             in_time ? "" : fmt::format(" within {} s", kPosterTime.count()))};
  auto small = shrink_jpeg(jpeg, kThumbnailWidth);
  if (!small) return small.error();
  return std::make_shared<const std::vector<uint8_t>>(std::move(*small));
}

}  // namespace hdrcast
