// Frame-to-frame brightness change of the output, binned, and its regression on the input's.
#include "stability/brightness_change.h"

#include <algorithm>

namespace hdrcast {

void BrightnessChange::count(Histogram& h, double change) {
  const double a = std::abs(change);
  int bin = 0;
  if (a >= 1e-6) bin = std::min(kBins - 1, 1 + int(std::floor((std::log10(a) + 6) * kPerDecade)));
  ++h[size_t(bin)];
}

double BrightnessChange::percentile(const Histogram& h, int64_t total, double q) {
  if (total == 0) return 0;
  const int64_t rank = std::max<int64_t>(1, int64_t(std::ceil(q * double(total))));
  int64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += h[size_t(b)];
    if (seen >= rank) return b == 0 ? 0.0 : std::pow(10.0, double(b - 1) / kPerDecade - 6);
  }
  return 100.0;
}

void BrightnessChange::add(double in_log2, double out_log2) {
  if (!std::isfinite(in_log2) || !std::isfinite(out_log2)) {
    last_in_ = last_out_ = NAN;  // a gap: no change across it
    return;
  }
  if (std::isfinite(last_in_)) {
    const double di = in_log2 - last_in_, d_out = out_log2 - last_out_;
    count(out_, d_out);
    count(in_, di);
    ++steps_;
    max_out_ = std::max(max_out_, std::abs(d_out));
    max_in_ = std::max(max_in_, std::abs(di));
    sum_oo_ += d_out * d_out;
    sum_io_ += di * d_out;
    sum_ii_ += di * di;
  }
  last_in_ = in_log2;
  last_out_ = out_log2;
}

BrightnessChange::Summary BrightnessChange::summary() const {
  Summary s;
  s.steps = steps_;
  s.p50 = percentile(out_, steps_, 0.5);
  s.p99 = percentile(out_, steps_, 0.99);
  s.max = max_out_;
  s.input_p99 = percentile(in_, steps_, 0.99);
  s.input_max = max_in_;
  if (sum_ii_ > 0) s.gain = sum_io_ / sum_ii_;
  // Residual of the fit: sum (o - g i)^2 = sum o^2 - g sum i o.
  if (sum_oo_ > 0) s.explained = std::clamp(s.gain * sum_io_ / sum_oo_, 0.0, 1.0);
  return s;
}

}  // namespace hdrcast
