// FolderWatch: inotify (IN_CLOSE_WRITE, IN_MOVED_TO) and an eventfd for the stop, under poll.
#include "pipeline/folder_watch.h"

#include <fmt/format.h>
#include <poll.h>
#include <pthread.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hdrcast {

FolderWatch::~FolderWatch() {
  stop();
}

Result<void> FolderWatch::start(const std::string& folder,
                                std::function<void(const std::string&)> on_file) {
  on_file_ = std::move(on_file);
  inotify_fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  stop_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (inotify_fd_ < 0 || stop_fd_ < 0 ||
      inotify_add_watch(inotify_fd_, folder.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO | IN_ONLYDIR) <
          0) {
    const std::string why = std::strerror(errno);
    stop();
    return Error{ErrorCode::io, fmt::format("{}: cannot follow the folder: {}", folder, why)};
  }
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "hdrcast-watch");
  return {};
}

void FolderWatch::run() {
  alignas(inotify_event) char buffer[16 * 1024];
  pollfd fds[2] = {{inotify_fd_, POLLIN, 0}, {stop_fd_, POLLIN, 0}};
  while (true) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      spdlog::error("folder watch: poll: {}", std::strerror(errno));
      return;
    }
    if (fds[1].revents) return;
    const ssize_t n = read(inotify_fd_, buffer, sizeof buffer);
    if (n <= 0) continue;
    for (ssize_t at = 0; at < n;) {
      const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
      if (e->mask & IN_Q_OVERFLOW) spdlog::warn("folder watch: events lost (queue overflow)");
      if (e->len > 0 && !(e->mask & IN_ISDIR)) {
        const std::string name(e->name);
        if (!name.empty() && name[0] != '.') on_file_(name);  // hidden: a writer's temporary
      }
      at += ssize_t(sizeof(inotify_event) + e->len);
    }
  }
}

void FolderWatch::stop() {
  if (thread_.joinable()) {
    const uint64_t one = 1;
    [[maybe_unused]] const ssize_t w = write(stop_fd_, &one, sizeof one);
    thread_.join();
  }
  if (inotify_fd_ >= 0) close(inotify_fd_);
  if (stop_fd_ >= 0) close(stop_fd_);
  inotify_fd_ = stop_fd_ = -1;
}

}  // namespace hdrcast
