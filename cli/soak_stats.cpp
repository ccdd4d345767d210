// SoakStats: the per-frame stability figures of `hdrcast soak`.
#include "soak_stats.h"

#include <algorithm>

namespace hdrcast {

void SoakStats::add(const TraceRow& r) {
  ++frames_;
  for (double v : {r.key, r.target, r.adapted, r.exposure, r.out_mean})
    nonfinite_ += !std::isfinite(v);
  if (std::isfinite(r.adapted)) {
    adapted_min_ = std::min(adapted_min_, r.adapted);
    adapted_max_ = std::max(adapted_max_, r.adapted);
  }
  if (std::isfinite(last_mean_) && std::isfinite(r.out_mean))
    worst_step_ = std::max(worst_step_, std::fabs(r.out_mean - last_mean_));
  last_mean_ = r.out_mean;
}

nlohmann::json SoakStats::to_json() const {
  return {{"frames", frames_},
          {"nonfinite_values", nonfinite_},
          {"adapted_min", adapted_min()},
          {"adapted_max", adapted_max()},
          {"worst_out_mean_step", worst_step_}};
}

}  // namespace hdrcast
