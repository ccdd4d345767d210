// The gain_map stage of `hdrcast bench`: what an Ultra HDR frame costs over the SDR JPEG alone,
// and how closely a decoder's reconstruction from the two JPEGs gives the HDR frame back.
#pragma once

#include <string>
#include <vector>

#include "bench_stages/pictures.h"
#include "bench_stages/report.h"

namespace hdrcast {

// At 1080p on the sky and each real picture, then on each RGBE file in `files` at its own size.
std::vector<BenchRow> bench_gain_map(double min_seconds, const std::vector<BenchPicture>& pictures,
                                     const std::vector<std::string>& files);

}  // namespace hdrcast
