// Playlist: the switch starts the next channel and waits (a little) for its first frame before
// it takes the relay, so the stream shows the old channel until the new one has a picture.
#include "channels/playlist.h"

#include <fmt/format.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace hdrcast {

namespace {
constexpr auto kMinimumDwell = std::chrono::seconds(10);
constexpr auto kFirstFrameWait = std::chrono::seconds(3);
}  // namespace

Playlist::Playlist(ChannelManager& channels, std::vector<Channel*> items,
                   std::optional<std::chrono::milliseconds> dwell)
    : channels_(channels), items_(std::move(items)), dwell_(dwell) {
  for (const Channel* c : items_)
    if (c->entry().width > 0 && c->entry().height > 0) {
      width_ = c->entry().width;
      height_ = c->entry().height;
      break;
    }
}

bool Playlist::letterboxed(const Channel& c) const {
  const int w = c.entry().width, h = c.entry().height;
  return width_ > 0 && w > 0 && h > 0 && (w != width_ || h != height_);
}

Playlist::~Playlist() {
  stop();
}

std::chrono::milliseconds Playlist::dwell_of(const Channel& c) const {
  if (dwell_) return *dwell_;
  const auto pass = std::chrono::milliseconds(
      int64_t(1000.0 * double(c.entry().frame_count) / std::max(c.entry().scene.fps, 1e-3)));
  return std::max<std::chrono::milliseconds>(pass, kMinimumDwell);
}

std::optional<Playlist::Feed> Playlist::prepare(Channel& c) {
  Feed feed{&c, &c.hub(), -1};
  Result<void> r;
  if (letterboxed(c)) {
    auto slot = c.renditions().acquire(RenditionKey{.width = width_, .box_height = height_});
    if (slot) {
      feed.slot = *slot;
      feed.hub = &c.renditions().hub(*slot);
      r = channels_.use(c, *feed.hub);
      if (!r) c.renditions().release(*slot);
    } else {
      r = slot.error();
    }
  } else {
    r = channels_.use(c, true);
  }
  if (!r) {
    const std::string why =
        fmt::format("channel {} cannot go on air: {}", c.name(), r.error().message);
    std::lock_guard lock(mutex_);
    if (why != cannot_switch_) spdlog::warn("playlist: {}", why);
    cannot_switch_ = why;
    return std::nullopt;
  }
  // The stream keeps the old picture until the new channel has one (or a few seconds pass).
  const auto latest = feed.hub->latest();
  feed.hub->wait_newer(latest ? latest->sequence : 0, kFirstFrameWait);
  return feed;
}

void Playlist::release(const Feed& feed) {
  feed.hub->set_relay(nullptr);
  if (feed.slot < 0) {
    channels_.detach(*feed.channel);
    return;
  }
  channels_.detach(*feed.channel, *feed.hub);
  feed.channel->renditions().release(feed.slot);
}

void Playlist::put_on_air(const Feed& feed, size_t index) {
  const Feed previous = feed_;
  if (previous.hub) previous.hub->set_relay(nullptr);
  feed.hub->set_relay(&hub_);
  feed_ = feed;
  if (previous.hub) release(previous);  // after the attach of the new one: one playlist of one
  index_ = index;
  switch_at_ = SteadyClock::now() + dwell_of(*feed.channel);
  spdlog::info("playlist: {} on air for {} s{}", feed.channel->name(),
               dwell_of(*feed.channel).count() / 1000.0,
               feed.slot >= 0 ? fmt::format(", letterboxed into {}x{}", width_, height_) : "");
}

void Playlist::start() {
  if (thread_.joinable() || items_.empty()) return;
  const auto ready = prepare(*items_[0]);
  std::lock_guard lock(mutex_);
  if (ready) {
    put_on_air(*ready, 0);
  } else {
    switch_at_ = SteadyClock::now() + std::chrono::seconds(1);  // the next one, soon
  }
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "hdrcast-list");
}

void Playlist::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (wake_.wait_until(lock, switch_at_, [this] { return stopping_; })) break;
    if (SteadyClock::now() < switch_at_) continue;
    const size_t index = (index_ + 1) % items_.size();
    Channel& next = *items_[index];
    if (&next == feed_.channel) {  // the others were passed over: it stays on, no switch
      index_ = index;
      switch_at_ = SteadyClock::now() + dwell_of(next);
      continue;
    }
    lock.unlock();  // api/state reads the status meanwhile
    const auto ready = prepare(next);
    lock.lock();
    if (stopping_) {
      if (ready) release(*ready);
      break;
    }
    if (!ready) {
      index_ = index;  // passed over; the one after it, soon
      switch_at_ = SteadyClock::now() + std::chrono::seconds(1);
      continue;
    }
    put_on_air(*ready, index);
    ++switches_;
    cannot_switch_.clear();
  }
}

void Playlist::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (feed_.hub) {
    release(feed_);
    feed_ = Feed{};
  }
  hub_.stop();
}

Channel& Playlist::on_air() const {
  std::lock_guard lock(mutex_);
  return feed_.channel ? *feed_.channel : *items_[index_];
}

PlaylistStatus Playlist::status() const {
  std::lock_guard lock(mutex_);
  PlaylistStatus s;
  for (const Channel* c : items_) s.items.push_back(c->name());
  s.on = feed_.channel ? feed_.channel->name() : "";
  s.next = items_[(index_ + 1) % items_.size()]->name();
  s.seconds_left =
      std::max(0.0, std::chrono::duration<double>(switch_at_ - SteadyClock::now()).count());
  s.switches = switches_;
  s.cannot_switch = cannot_switch_;
  s.width = width_;
  s.height = height_;
  for (const Channel* c : items_)
    if (letterboxed(*c)) s.letterboxed.push_back(c->name());
  return s;
}

}  // namespace hdrcast
