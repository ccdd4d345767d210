// The 1080p frame the key, tonemap and pipeline benchmarks share: a procedural daylight sky.
#pragma once

#include "base/image.h"
#include "rgbe/decoder.h"

namespace hdrcast {

struct BenchFrame {
  RgbeImage rgbe;
  FloatImage rgb;  // rgbe decoded in the radiance convention
  RgbeToFloatParams decode;
  std::string name;
};

// Built once per process.
const BenchFrame& bench_frame_1080p();

}  // namespace hdrcast
