// The tonemap stage of `hdrcast bench`: 8-bit output error of each method against its run time.
#pragma once

#include <vector>

#include "bench_stages/report.h"

namespace hdrcast {

std::vector<BenchRow> bench_tonemap(double min_seconds);

}  // namespace hdrcast
