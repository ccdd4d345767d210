// The decode stage of `hdrcast bench`: our kernels against stb_image, OpenImageIO and memcpy.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bench_stages/report.h"

namespace hdrcast {

struct DecodeBenchInput {
  std::string name;  // e.g. "sky-rle-1920x1080"
  std::vector<uint8_t> bytes;
};

// Realistic procedural sky frames: RLE at 1024x768, 1920x1080 and 3840x2160, and a flat 1080p.
std::vector<DecodeBenchInput> default_decode_inputs();

struct DecodeBenchSettings {
  double min_seconds = 0.25;  // per measurement
  bool peers = true;          // stb_image and OpenImageIO
};

std::vector<BenchRow> bench_decode(const std::vector<DecodeBenchInput>& inputs,
                                   const DecodeBenchSettings& settings);

}  // namespace hdrcast
