// A kiosk playlist (--playlist A,B,C [--dwell S]): one channel on air at a time, each for its
// dwell (default: one pass of its sequence at its rate, at least 10 s), in order, round and
// round. Its hub takes the frames of the channel on air, so a stream of the playlist goes from
// one channel to the next without reconnecting, at one size: the first item's; an item of
// another size goes on air as a letterboxed rendition of that size (a client reading one
// connection, a recorder or OpenCV, expects one size).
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
  int width = 0, height = 0;             // of every frame of the playlist's stream (0: unknown)
  std::vector<std::string> letterboxed;  // the items of another size, scaled into it
};

class Playlist {
 public:
  // `items` are channels of `channels`; `dwell` empty: each item's own.
  Playlist(ChannelManager& channels, std::vector<Channel*> items,
           std::optional<std::chrono::milliseconds> dwell);
  ~Playlist();  // stop()
  Playlist(const Playlist&) = delete;
  Playlist& operator=(const Playlist&) = delete;

  // Puts the first item on air (it runs and counts the playlist as a viewer) and switches on a
  // thread of its own.
  void start();
  void stop();  // idempotent; the item on air is released

  Channel& on_air() const;
  FrameHub& hub() { return hub_; }
  PlaylistStatus status() const;

 private:
  // What feeds the playlist's hub: a channel's own hub, or its letterboxed rendition.
  struct Feed {
    Channel* channel = nullptr;
    FrameHub* hub = nullptr;
    int slot = -1;  // the rendition's, or -1
  };
  std::chrono::milliseconds dwell_of(const Channel& c) const;
  bool letterboxed(const Channel& c) const;  // of another (known) size than the playlist's
  // Starts `c` with the playlist as a viewer (of its rendition at the playlist's size when it
  // is of another) and waits (a little) for its first frame; empty if it cannot start.
  std::optional<Feed> prepare(Channel& c);
  void release(const Feed& feed);  // the relay and the viewer let go
  // Moves the relay and the playlist's viewer to `feed` (prepared); mutex_ held.
  void put_on_air(const Feed& feed, size_t index);
  void run();

  ChannelManager& channels_;
  const std::vector<Channel*> items_;
  const std::optional<std::chrono::milliseconds> dwell_;
  int width_ = 0, height_ = 0;  // the first item's with a known size
  FrameHub hub_;

  mutable std::mutex mutex_;  // guards what follows
  std::condition_variable wake_;
  size_t index_ = 0;  // the item on air, or the last one tried
  Feed feed_;  // the channel on air (the playlist watches it) and what of it relays; empty: none
  SteadyClock::time_point switch_at_;
  int switches_ = 0;
  std::string cannot_switch_;  // PlaylistStatus::cannot_switch
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace hdrcast
