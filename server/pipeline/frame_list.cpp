// FrameList: a vector under a mutex, a condition variable for its growth, and the stamps of the
// files that failed.
#include "pipeline/frame_list.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>

namespace hdrcast {

FrameList::FileStamp FrameList::stamp_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {int64_t(st.st_size), int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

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

bool FrameList::note_failed(size_t index, const FileStamp& before) {
  std::string path;
  {
    std::lock_guard lock(mutex_);
    if (index >= frames_.size()) return false;
    path = frames_[index].path;
  }
  if (stamp_of(path) != before) return true;  // written while it was read
  std::lock_guard lock(mutex_);
  if (failed_.size() < 100'000 || failed_.count(path)) failed_[path] = before;
  return false;
}

std::optional<size_t> FrameList::changed(const std::string& name) {
  const std::string path = (std::filesystem::path(frames_folder(scene_)) / name).string();
  const FileStamp now = stamp_of(path);
  std::lock_guard lock(mutex_);
  const auto failed = failed_.find(path);
  if (failed == failed_.end() || failed->second == now) return std::nullopt;
  failed_.erase(failed);
  const auto at = std::find_if(frames_.begin(), frames_.end(),
                               [&](const FrameRef& f) { return f.path == path; });
  if (at == frames_.end()) return std::nullopt;
  return size_t(at - frames_.begin());
}

}  // namespace hdrcast
