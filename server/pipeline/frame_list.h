// The frames a pipeline plays, shared by its threads: fixed for most scenes, growing for a
// followed folder (scene.follow) as its FolderWatch reports new files. The decoder waits on it
// at the end of a live sequence.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include "scene/frame_sequence.h"
#include "scene/scene.h"

namespace hdrcast {

class FrameList {
 public:
  FrameList(const Scene& scene, std::vector<FrameRef> frames);
  size_t size() const;
  FrameRef at(size_t index) const;
  // A file called `name` appeared in the folder: listed if it is a frame of the scene.
  bool add_file(const std::string& name);
  // Waits until there are more than `count` frames, or `timeout` passes; true if there are.
  bool wait_for_more(size_t count, std::chrono::milliseconds timeout) const;
  int64_t added() const;  // frames listed after the start

 private:
  const Scene& scene_;
  mutable std::mutex mutex_;
  mutable std::condition_variable grew_;
  std::vector<FrameRef> frames_;
  int64_t added_ = 0;
};

}  // namespace hdrcast
