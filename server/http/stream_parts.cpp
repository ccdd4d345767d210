// StreamParts: the current part under a mutex, and a free list its buffers return to.
#include "http/stream_parts.h"

#include <fmt/format.h>

namespace hdrcast {

StreamParts::StreamParts(std::string boundary)
    : boundary_(std::move(boundary)), opening_(fmt::format("--{}\r\n", boundary_)) {}

std::shared_ptr<const std::string> StreamParts::part_for(const EncodedFrame& frame) {
  std::lock_guard lock(mutex_);
  if (current_ && sequence_ == frame.sequence) return current_;
  // A stream that took its frame from the hub just before a newer one came gets a part of its
  // own, and the newer part stays current.
  const bool older = current_ && frame.sequence < sequence_;
  if (!older) current_.reset();  // back to the free list now if no stream is sending it
  std::unique_ptr<std::string> buffer;
  {
    std::lock_guard free_lock(free_->mutex);
    if (!free_->buffers.empty()) {
      buffer = std::move(free_->buffers.back());
      free_->buffers.pop_back();
    }
  }
  if (!buffer) buffer = std::make_unique<std::string>();
  std::string& part = *buffer;
  part.clear();
  fmt::format_to(std::back_inserter(part),
                 "Content-Type: image/jpeg\r\nContent-Length: {}\r\nX-Frame: {}\r\n"
                 "X-Timestamp: {:.6f}\r\n\r\n",
                 frame.jpeg.size(), frame.frame, frame.unix_time);
  part.append(reinterpret_cast<const char*>(frame.jpeg.data()), frame.jpeg.size());
  fmt::format_to(std::back_inserter(part), "\r\n--{}\r\n", boundary_);
  std::shared_ptr<const std::string> made(buffer.release(), [free = free_](const std::string* s) {
    std::unique_ptr<std::string> owned(const_cast<std::string*>(s));
    std::lock_guard free_lock(free->mutex);
    try {
      free->buffers.push_back(std::move(owned));
    } catch (...) {  // no room in the list: the buffer is freed instead
    }
  });
  if (older) return made;
  sequence_ = frame.sequence;
  current_ = std::move(made);
  return current_;
}

void StreamParts::clear() {
  std::lock_guard lock(mutex_);
  current_.reset();
  std::lock_guard free_lock(free_->mutex);
  free_->buffers.clear();
}

}  // namespace hdrcast
