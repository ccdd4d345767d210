// The decode stage of `hdrcast bench` for frames in float formats (`bench decode FILE.exr`):
// our OpenEXR reader with each half-to-float kernel against OpenImageIO's own reader.
#pragma once

#include <string>
#include <vector>

#include "bench_stages/report.h"

namespace hdrcast {

// One row a kernel, and one for OpenImageIO, per file: wall and CPU milliseconds per frame
// (the reader runs OpenEXR's chunk threads, one per CPU), and the largest difference from
// OpenImageIO's values (0 for every lossless and lossy compression alike: both decode the
// same bits).
std::vector<BenchRow> bench_float_decode(const std::vector<std::string>& files, double min_seconds);

}  // namespace hdrcast
