// Reads a whole file into a reusable byte buffer, in one large read, with a size limit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/frame_memory.h"

namespace hdrcast {

// Replaces `out` with the file's bytes (capacity kept for the next call).
Result<void> read_file_bytes(const std::string& path, FrameBytes& out, size_t max_bytes);
// Writes `bytes` to `path` atomically enough for frame sequences: to a temporary, then renamed.
Result<void> write_file_bytes(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace hdrcast
