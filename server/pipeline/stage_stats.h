// Per-stage timings: a window of recent samples for p50 / p99, and cumulative histogram
// buckets and sums for /metrics. Thread-safe; recording is one short lock.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace hdrcast {

class StageStats {
 public:
  static constexpr std::array<double, 10> kBucketsMs = {0.5, 1, 2, 4, 8, 16, 33, 66, 133, 1000};

  void record(double ms);
  struct Summary {
    double p50 = 0, p99 = 0, mean = 0;
    uint64_t count = 0;
    double sum_ms = 0;
    std::array<uint64_t, kBucketsMs.size()> buckets{};  // cumulative: samples <= bound
  };
  Summary summary() const;

 private:
  mutable std::mutex mutex_;
  std::vector<double> window_ = std::vector<double>(1024, 0.0);
  size_t next_ = 0;
  uint64_t count_ = 0;
  double sum_ = 0;
  std::array<uint64_t, kBucketsMs.size()> buckets_{};
};

}  // namespace hdrcast
