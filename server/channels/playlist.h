// A kiosk playlist (--playlist A,B,C [--dwell S]): one channel on air at a time, each for its
// dwell (default: one pass of its sequence at its rate, at least 10 s), in order, round and
// round. Its hub takes the frames of the channel on air, so a stream of the playlist goes from
// one channel to the next without reconnecting.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "channels/channel_manager.h"

namespace hdrcast {

struct PlaylistStatus {
  std::vector<std::string> items;
  std::string on, next;
  double seconds_left = 0;  // until the switch to `next`
  int switches = 0;         // switches that happened (to another channel)
  // Why the last switch could not be made (the next channel could not start), until one is.
  std::string cannot_switch;
};

class Playlist {
 public:
  // `items` are channels of `channels`; `dwell` empty: each item's own.
  Playlist(ChannelManager& channels, std::vector<Channel*> items,
           std::optional<std::chrono::milliseconds> dwell, const std::string& boundary);
  ~Playlist();  // stop()
  Playlist(const Playlist&) = delete;
  Playlist& operator=(const Playlist&) = delete;

  // Puts the first item on air (it runs and counts the playlist as a viewer) and switches on a
  // thread of its own.
  void start();
  void stop();  // idempotent; the item on air is released

  Channel& on_air() const;
  FrameHub& hub() { return hub_; }
  StreamParts& parts() { return parts_; }
  PlaylistStatus status() const;

 private:
  std::chrono::milliseconds dwell_of(const Channel& c) const;
  // Starts `c` with the playlist as a viewer and waits (a little) for its first frame; false
  // if it cannot start.
  bool prepare(Channel& c);
  // Moves the relay and the playlist's viewer to `c` (prepared); mutex_ held.
  void put_on_air(Channel& c, size_t index);
  void run();

  ChannelManager& channels_;
  const std::vector<Channel*> items_;
  const std::optional<std::chrono::milliseconds> dwell_;
  FrameHub hub_;
  StreamParts parts_;

  mutable std::mutex mutex_;  // guards what follows
  std::condition_variable wake_;
  size_t index_ = 0;             // the item on air, or the last one tried
  Channel* attached_ = nullptr;  // the channel on air: the playlist watches it, it relays
  SteadyClock::time_point switch_at_;
  int switches_ = 0;
  std::string cannot_switch_;  // PlaylistStatus::cannot_switch
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace hdrcast
