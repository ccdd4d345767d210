// StageStats: a ring of the last 1024 samples; percentiles by nth_element on a copy.
#include "pipeline/stage_stats.h"

#include <algorithm>

namespace hdrcast {

std::string_view to_string(Timing t) {
  switch (t) {
    case Timing::decode:
      return "decode";
    case Timing::key:
      return "key";
    case Timing::tonemap:
      return "tonemap";
    case Timing::render:
      return "render";
    case Timing::encode:
      return "encode";
    case Timing::rendition:
      return "rendition";
    case Timing::gain_map:
      return "gain_map";
    case Timing::frame:
      return "frame";
    case Timing::latency:
      return "latency";
  }
  return "?";
}

void StageStats::record(double ms) {
  std::lock_guard lock(mutex_);
  window_[next_ % window_.size()] = ms;
  ++next_;
  ++count_;
  sum_ += ms;
  for (size_t i = 0; i < kBucketsMs.size(); ++i)
    if (ms <= kBucketsMs[i]) ++buckets_[i];
}

StageStats::Summary StageStats::summary() const {
  std::vector<double> v;
  Summary s;
  {
    std::lock_guard lock(mutex_);
    v.assign(window_.begin(), window_.begin() + long(std::min(next_, window_.size())));
    s.count = count_;
    s.sum_ms = sum_;
    s.buckets = buckets_;
  }
  if (v.empty()) return s;
  auto at = [&](double q) {
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
  };
  double total = 0;
  for (double x : v) total += x;
  s.mean = total / double(v.size());
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  return s;
}

}  // namespace hdrcast
