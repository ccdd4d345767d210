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

// A gap of at most this many numbers in a numbered sequence is frames missing (listed, and
// reported as missing when played); a longer one is a jump in the numbering, passed over, so
// that one far number (9999999.hdr beside 0001.hdr) costs one entry, not millions.
constexpr int kLongestListedGap = 64;

// Lists the frames: for a pattern, every number from the lowest to the highest file present
// (gaps of up to kLongestListedGap included, so they are reported as missing when played);
// for a folder, its .hdr files by name; for a file, itself. No frame at all is an error, except
// in a followed folder (scene.follow), which may start empty. At most max_frames entries.
Result<std::vector<FrameRef>> resolve_frames(const Scene& scene, size_t max_frames = 10'000'000);

// The folder the frames are listed from: a pattern's or a file's folder, or the folder itself.
std::string frames_folder(const Scene& scene);

// A file called `name` appeared in frames_folder(scene) (a followed folder): `frames` as
// resolve_frames would list them now. For a pattern, a number past the last is appended with
// any listed gap before it, one inside a jump takes its place by number; for a folder, a new
// .hdr name takes its place by name. False, and
// `frames` unchanged, when the file is no frame of the scene, is listed already, or the list
// would pass `max_frames`.
bool add_frame_file(const Scene& scene, const std::string& name, std::vector<FrameRef>& frames,
                    size_t max_frames = 10'000'000);

}  // namespace hdrcast
