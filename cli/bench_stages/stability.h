// The stability stage of `hdrcast bench`: what the stability measures cost per frame (the
// display histogram, the sample grid and the windows), against the frame's own stages.
#pragma once

#include <vector>

#include "base/kernel_isa.h"
#include "bench_stages/pictures.h"
#include "bench_stages/report.h"

namespace hdrcast {

std::vector<BenchRow> bench_stability(double min_seconds, const std::vector<BenchPicture>& pictures,
                                      KernelIsa isa);

}  // namespace hdrcast
