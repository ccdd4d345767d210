// Follows a folder with inotify: each file closed after writing, or renamed into the folder,
// is reported by name, on a thread of its own ("hdrcast-watch"). A file still being written
// is not reported until it is closed, so no reader sees it half-written.
#pragma once

#include <functional>
#include <string>
#include <thread>

#include "base/error.h"

namespace hdrcast {

class FolderWatch {
 public:
  FolderWatch() = default;
  ~FolderWatch();  // stop()
  FolderWatch(const FolderWatch&) = delete;
  FolderWatch& operator=(const FolderWatch&) = delete;

  // Watches `folder`, calling `on_file(name)` for every file closed after writing or moved in.
  Result<void> start(const std::string& folder, std::function<void(const std::string&)> on_file);
  void stop();  // idempotent

 private:
  void run();

  int inotify_fd_ = -1;
  int stop_fd_ = -1;  // eventfd
  std::function<void(const std::string&)> on_file_;
  std::thread thread_;
};

}  // namespace hdrcast
