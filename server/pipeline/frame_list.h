// The frames a pipeline plays, shared by its threads: fixed for most scenes, growing for a
// followed folder (scene.follow) as its FolderWatch reports new files. The decoder waits on it
// at the end of a live sequence.
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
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
  // A file's size and modification time (size -1: it cannot be read).
  struct FileStamp {
    int64_t size = -1;
    int64_t mtime_ns = 0;
    bool operator==(const FileStamp&) const = default;
  };
  static FileStamp stamp_of(const std::string& path);
  // The frame at `index` could not be read; its file was as `before` when the read began.
  // Remembered, so that a later change of the file has it read again (changed()). True when
  // the file has changed already (written while it was read): read it again now.
  bool note_failed(size_t index, const FileStamp& before);
  // A file called `name` was closed or renamed into the folder again: the index of its frame
  // when that frame failed and the file's size or time has changed since; else nothing.
  std::optional<size_t> changed(const std::string& name);

 private:
  const Scene& scene_;
  mutable std::mutex mutex_;
  mutable std::condition_variable grew_;
  std::vector<FrameRef> frames_;
  int64_t added_ = 0;
  std::map<std::string, FileStamp> failed_;  // by path: the file as it was when it failed
};

}  // namespace hdrcast
