// The shade stage of `hdrcast bench`: the environment-mapped sphere at 1080p in mirror and
// exact modes per kernel, and the cube map build, against the double reference.
#pragma once

#include <vector>

#include "bench_stages/report.h"

namespace hdrcast {

std::vector<BenchRow> bench_shade(double min_seconds);

}  // namespace hdrcast
