// The real pictures the pipeline benchmark plays: Debian blender-data's CC0 HDRIs, found on disk.
#pragma once

#include <string>
#include <vector>

#include "base/image.h"

namespace hdrcast {

struct BenchPicture {
  std::string name;  // "city", "forest", "night"
  FloatImage image;  // as read (1024x512 equirectangular)
};

// The folder holding city.exr, forest.exr and night.exr: `dir` if given, else HDRCAST_PICTURES,
// else third_party_data/blender-studiolights under the working folder or the folder above the
// executable's (scripts/lib/common.sh's ensure_real_environments fills it). Empty if none.
std::string find_pictures_dir(const std::string& dir);
// Reads those of the three the folder has; a note on stderr for each that cannot be read.
std::vector<BenchPicture> read_bench_pictures(const std::string& dir);

// The frames the pipeline and stability benchmarks play at one size: the procedural sky, then
// each real picture cut to the aspect ratio and resampled (fit_picture).
struct BenchInput {
  std::string name;
  FloatImage base;
};
std::vector<BenchInput> bench_inputs_at(int width, int height,
                                        const std::vector<BenchPicture>& pictures);

}  // namespace hdrcast
