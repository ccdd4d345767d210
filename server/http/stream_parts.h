// The multipart/x-mixed-replace part of the newest frame, built once per frame and shared by
// every stream, so each client gets a frame in one write. Part buffers are recycled.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pipeline/frame_hub.h"

namespace hdrcast {

// The boundary between the parts of every stream (the Content-Type names it).
constexpr const char* kMjpegBoundary = "hdrcastframe";

class StreamParts {
 public:
  explicit StreamParts(std::string boundary);
  // The part of `frame`: its headers, the JPEG, then the next part's boundary line (Chromium
  // shows a part only once it sees the next one begin). Built by the first stream to ask.
  std::shared_ptr<const std::string> part_for(const EncodedFrame& frame);
  // What a stream starts with: the first boundary line.
  const std::string& opening() const { return opening_; }
  // Lets go of the current part and the free buffers (parts still being sent stay theirs).
  void clear();

 private:
  // Buffers no part holds; a part's buffer comes back when its last stream lets go of it.
  struct FreeBuffers {
    std::mutex mutex;
    std::vector<std::unique_ptr<std::string>> buffers;
  };

  const std::string boundary_, opening_;
  const std::shared_ptr<FreeBuffers> free_ = std::make_shared<FreeBuffers>();
  std::mutex mutex_;
  int64_t sequence_ = 0;  // EncodedFrame::sequence of current_
  std::shared_ptr<const std::string> current_;
};

}  // namespace hdrcast
