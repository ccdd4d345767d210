// The channels of the service and their lifetimes: a channel starts when a viewer comes, stops
// when none has come for the idle time, and at most max_active run at once (an unwatched one
// makes room for a viewer of another; a channel watched by someone never does).
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "channels/channel.h"

namespace hdrcast {

struct ChannelManagerOptions {
  int max_active = 8;
  std::chrono::milliseconds idle_stop{30'000};  // 0: a channel once started never stops
  std::string default_channel;                  // empty: the first
  KernelIsa isa = KernelIsa::scalar;
  uint64_t max_frame_pixels = kDefaultMaxFramePixels;  // of every channel's pipeline
  // Each running channel's frame cache (PipelineOptions::frame_cache_bytes): by default a
  // loop of 10 s of 1080p frames at 400 KB; freed when the channel stops.
  size_t frame_cache_bytes = size_t(128) << 20;
  // What all running channels' caches hold together at most (FrameCacheBudget): four
  // channels' worth, so --max-active 8 cannot hold 1 GiB of JPEGs.
  size_t frame_cache_total_bytes = size_t(512) << 20;
};

class ChannelManager {
 public:
  ChannelManager(std::vector<LibraryScene> channels, ChannelManagerOptions options);
  ~ChannelManager();  // stop_all()
  ChannelManager(const ChannelManager&) = delete;
  ChannelManager& operator=(const ChannelManager&) = delete;

  // An error if --default names no channel.
  Result<void> validate() const;

  Channel* find(std::string_view name) const;  // by exact name; null if there is none
  Channel& default_channel() const { return *default_; }
  const std::vector<std::unique_ptr<Channel>>& channels() const { return channels_; }
  const ChannelManagerOptions& options() const { return options_; }
  const FrameCacheBudget& frame_cache_budget() const { return *frame_cache_budget_; }
  int active() const;

  // Marks the channel used now and starts it if it is stopped, stopping the least recently
  // used unwatched channel when max_active run; with `attach`, also counts a viewer (a stream;
  // release with detach()). An error when every running channel is watched, or its frames are
  // gone.
  Result<void> use(Channel& channel, bool attach = false);
  void detach(Channel& channel);
  // The same for a stream of another of the channel's hubs (a rendition's).
  Result<void> use(Channel& channel, FrameHub& attach_to);
  void detach(Channel& channel, FrameHub& from);

  // Stops channels idle for options.idle_stop, on a thread of its own, until stop_all().
  void start_idle_stopper();
  void stop_all();

 private:
  Result<void> use_attaching(Channel& channel, FrameHub* attach_to);
  void stop_idle();

  const ChannelManagerOptions options_;
  const std::shared_ptr<FrameCacheBudget> frame_cache_budget_;
  std::vector<std::unique_ptr<Channel>> channels_;
  Channel* default_ = nullptr;
  bool default_found_ = true;

  mutable std::mutex mutex_;  // starts, stops and attaches: one decision at a time
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread idle_stopper_;
};

}  // namespace hdrcast
