// FrameList: a vector under a mutex, and a condition variable for its growth.
#include "pipeline/frame_list.h"

namespace hdrcast {

FrameList::FrameList(const Scene& scene, std::vector<FrameRef> frames)
    : scene_(scene), frames_(std::move(frames)) {}

size_t FrameList::size() const {
  std::lock_guard lock(mutex_);
  return frames_.size();
}

FrameRef FrameList::at(size_t index) const {
  std::lock_guard lock(mutex_);
  return frames_.at(index);
}

bool FrameList::add_file(const std::string& name) {
  {
    std::lock_guard lock(mutex_);
    if (!add_frame_file(scene_, name, frames_)) return false;
    ++added_;
  }
  grew_.notify_all();
  return true;
}

bool FrameList::wait_for_more(size_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return grew_.wait_for(lock, timeout, [&] { return frames_.size() > count; });
}

int64_t FrameList::added() const {
  std::lock_guard lock(mutex_);
  return added_;
}

}  // namespace hdrcast
