// The stability figures of a soak or render run, gathered frame by frame from the trace rows:
// nonfinite values, the adapted luminance's range, the largest frame-to-frame change of
// out_mean, and (when the pipeline measured them) the temporal incoherence and the brightness
// change in stops.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/trace_log.h"
#include "stability/brightness_change.h"
#include "stability/temporal_incoherence.h"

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

  // Temporal incoherence over the run: the mean and the worst of the 11-frame windows, with
  // the worst window's output frames and times (so a person can seek to it).
  struct Incoherence {
    int64_t windows = 0;
    double mean = 0, max = 0;
    int64_t worst_first = -1, worst_last = -1;
    double worst_t0 = 0, worst_t1 = 0;
  };
  Incoherence global_incoherence() const { return global_; }
  Incoherence local_incoherence() const { return local_; }
  // With the key as the input series: differs from the global figure only where the key is
  // estimated (subsampled or robust metering), and is reported only then.
  Incoherence key_incoherence() const { return key_; }
  void set_key_estimated(bool estimated) { key_estimated_ = estimated; }
  BrightnessChange::Summary brightness_change() const { return brightness_.summary(); }
  bool measured() const { return measured_; }

  // The report's fields for these figures ("stability" only when measured).
  nlohmann::json to_json() const;
  // The stability measures in one line for the terminal (empty when not measured).
  std::string summary_line() const;
  // The running figures in a few words, for a long soak's progress line.
  std::string progress_words() const;

 private:
  void add_window(Incoherence& s, double c) const;
  int64_t frames_ = 0, nonfinite_ = 0;
  // The last window's frames and times: the worst window's first frame is among them.
  std::deque<std::pair<int64_t, double>> window_;
  bool key_estimated_ = false;
  double adapted_min_ = INFINITY, adapted_max_ = -INFINITY;
  double worst_step_ = 0, last_mean_ = NAN;
  bool measured_ = false;
  Incoherence global_, local_, key_;
  BrightnessChange brightness_;
};

}  // namespace hdrcast
