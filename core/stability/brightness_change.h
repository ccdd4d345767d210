// The output's brightness change from frame to frame, in stops (mean log2 display luminance),
// with its percentiles and how much of it the input's own change explains.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace hdrcast {

class BrightnessChange {
 public:
  // One frame: log2 of the input's key and the output's mean log2 display luminance.
  void add(double in_log2, double out_log2);

  struct Summary {
    int64_t steps = 0;                    // frame-to-frame changes counted
    double p50 = 0, p99 = 0, max = 0;     // |change of the output| in stops
    double input_p99 = 0, input_max = 0;  // |change of the input's key| in stops
    // R^2 of the output's changes against gain * the input's (least squares through 0): 1 when
    // the output moves only where and as the input does, 0 when its changes are its own.
    double explained = 0;
    double gain = 0;  // that gain: output stops per input stop
  };
  Summary summary() const;

 private:
  // |change| in log-spaced bins, 100 a decade from 1e-6 to 1e2 stops (bin 0: below 1e-6), so
  // the percentiles cost a fixed 6 KB however long the run (within 2.3 %).
  static constexpr int kDecades = 8, kPerDecade = 100, kBins = kDecades * kPerDecade + 2;
  using Histogram = std::array<int64_t, kBins>;
  static void count(Histogram& h, double change);
  static double percentile(const Histogram& h, int64_t total, double q);
  Histogram out_{}, in_{};
  int64_t steps_ = 0;
  double max_out_ = 0, max_in_ = 0;
  double sum_oo_ = 0, sum_io_ = 0, sum_ii_ = 0;
  double last_in_ = NAN, last_out_ = NAN;
};

}  // namespace hdrcast
