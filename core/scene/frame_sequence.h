// The frames a scene plays: a printf pattern, a folder of .hdr files or one file, in order.
#pragma once

#include <string>
#include <vector>

#include "base/error.h"
#include "scene/scene.h"

namespace hdrcast {

struct FrameRef {
  int number;        // the number in the file name (pattern), or the position in the folder
  std::string path;  // may not exist: a gap in a numbered sequence is a missing frame
};

// Lists the frames: for a pattern, every number from the lowest to the highest file present
// (gaps included, so they are reported as missing when played); for a folder, its .hdr files
// by name; for a file, itself. No frame at all is an error.
Result<std::vector<FrameRef>> resolve_frames(const Scene& scene, size_t max_frames = 10'000'000);

}  // namespace hdrcast
