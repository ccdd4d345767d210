// ChannelManager: every start, stop and attach decided under one mutex, so an idle stop never
// races a viewer arriving; the idle stopper looks a few times per idle period.
#include "channels/channel_manager.h"

#include <fmt/format.h>
#include <pthread.h>

#include <algorithm>

namespace hdrcast {

ChannelManager::ChannelManager(std::vector<LibraryScene> channels, ChannelManagerOptions options)
    : options_(std::move(options)),
      frame_cache_budget_(std::make_shared<FrameCacheBudget>(options_.frame_cache_total_bytes)) {
  for (auto& c : channels)
    channels_.push_back(std::make_unique<Channel>(std::move(c), options_.isa,
                                                  options_.max_frame_pixels,
                                                  options_.frame_cache_bytes, frame_cache_budget_));
  default_ = channels_.empty() ? nullptr : channels_.front().get();
  if (!options_.default_channel.empty()) {
    Channel* named = find(options_.default_channel);
    default_found_ = named != nullptr;
    if (named) default_ = named;
  }
}

ChannelManager::~ChannelManager() {
  stop_all();
}

Result<void> ChannelManager::validate() const {
  if (channels_.empty()) return Error{ErrorCode::usage, "no channel to serve"};
  if (!default_found_) {
    std::string names;
    for (const auto& c : channels_) names += (names.empty() ? "" : ", ") + c->name();
    return Error{ErrorCode::usage, fmt::format("--default {}: no such channel (there are: {})",
                                               options_.default_channel, names)};
  }
  return {};
}

Channel* ChannelManager::find(std::string_view name) const {
  for (const auto& c : channels_)
    if (c->name() == name) return c.get();
  return nullptr;
}

int ChannelManager::active() const {
  return int(std::count_if(channels_.begin(), channels_.end(),
                           [](const auto& c) { return c->running(); }));
}

Result<void> ChannelManager::use(Channel& channel, bool attach) {
  if (attach) return use(channel, channel.hub());
  return use_attaching(channel, nullptr);
}

Result<void> ChannelManager::use(Channel& channel, FrameHub& attach_to) {
  return use_attaching(channel, &attach_to);
}

Result<void> ChannelManager::use_attaching(Channel& channel, FrameHub* attach_to) {
  std::unique_lock lock(mutex_);
  if (stopping_) return Error{ErrorCode::unsupported, "the service is stopping"};
  channel.touch();
  if (!channel.running()) {
    if (active() >= options_.max_active) {
      Channel* oldest = nullptr;
      for (const auto& c : channels_)
        if (c.get() != &channel && c->running() && c->viewers() == 0 &&
            (!oldest || c->last_use() < oldest->last_use()))
          oldest = c.get();
      if (!oldest)
        return Error{ErrorCode::limit,
                     fmt::format("{} channels are running, each watched, and at most {} may "
                                 "(--max-active): channel {} cannot start until one is left",
                                 options_.max_active, options_.max_active, channel.name())};
      oldest->stop();
    }
    if (auto r = channel.start(); !r) return r;
  }
  if (attach_to) attach_to->attach();
  return {};
}

void ChannelManager::detach(Channel& channel) {
  detach(channel, channel.hub());
}

void ChannelManager::detach(Channel& channel, FrameHub& from) {
  std::lock_guard lock(mutex_);
  from.detach();
  channel.touch();  // the idle time starts when the last viewer goes
}

void ChannelManager::start_idle_stopper() {
  if (options_.idle_stop.count() <= 0 || idle_stopper_.joinable()) return;
  idle_stopper_ = std::thread([this] {
    const auto tick = std::clamp<std::chrono::milliseconds>(
        options_.idle_stop / 4, std::chrono::milliseconds(50), std::chrono::milliseconds(1000));
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, tick);
      if (stopping_) break;
      lock.unlock();
      stop_idle();
      lock.lock();
    }
  });
  pthread_setname_np(idle_stopper_.native_handle(), "hdrcast-idle");
}

void ChannelManager::stop_idle() {
  std::lock_guard lock(mutex_);
  const auto now = SteadyClock::now();
  for (const auto& c : channels_)
    if (c->viewers() == 0 && now - c->last_use() >= options_.idle_stop && c->running()) c->stop();
}

void ChannelManager::stop_all() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (idle_stopper_.joinable()) idle_stopper_.join();
  for (const auto& c : channels_) c->stop();
}

}  // namespace hdrcast
