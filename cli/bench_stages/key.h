// The key stage of `hdrcast bench`: every method's relative key error against its run time.
#pragma once

#include <vector>

#include "bench_stages/report.h"

namespace hdrcast {

std::vector<BenchRow> bench_key(double min_seconds);

}  // namespace hdrcast
