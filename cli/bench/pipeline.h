// The pipeline stage of `hdrcast bench`: decode, key, tone map and JPEG end to end on RLE
// sequences written to tmpfs, as `soak` runs them (every frame, as fast as it goes).
#pragma once

#include <vector>

#include "bench/report.h"

namespace hdrcast {

std::vector<BenchRow> bench_pipeline(double min_seconds);

}  // namespace hdrcast
