// The stability figures of a soak run, gathered frame by frame from the trace rows: nonfinite
// values, the adapted luminance's range and the largest frame-to-frame change of out_mean.
#pragma once

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "pipeline/trace_log.h"

namespace hdrcast {

// Not thread-safe: the pipeline calls on_frame one frame at a time, in output order.
class SoakStats {
 public:
  void add(const TraceRow& row);

  int64_t frames() const { return frames_; }
  // Nonfinite key, target, adapted, exposure or out_mean values, over all frames.
  int64_t nonfinite_values() const { return nonfinite_; }
  // The range of the finite adapted values (0 and 0 before the first).
  double adapted_min() const { return std::isfinite(adapted_min_) ? adapted_min_ : 0.0; }
  double adapted_max() const { return std::isfinite(adapted_max_) ? adapted_max_ : 0.0; }
  // The largest |out_mean[i] - out_mean[i-1]| over consecutive frames with finite means.
  double worst_out_mean_step() const { return worst_step_; }
  // The run passed: at least one frame, and every value finite.
  bool passed() const { return frames_ > 0 && nonfinite_ == 0; }

  // The report's fields for these figures.
  nlohmann::json to_json() const;

 private:
  int64_t frames_ = 0, nonfinite_ = 0;
  double adapted_min_ = INFINITY, adapted_max_ = -INFINITY;
  double worst_step_ = 0, last_mean_ = NAN;
};

}  // namespace hdrcast
