// Per-stage timings: a window of recent samples for p50 / p99, and cumulative histogram
// buckets and sums for /metrics. Thread-safe; recording is one short lock.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <string_view>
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

// What the pipeline times: its stages, and two totals per frame.
enum class Timing {
  decode,
  key,
  tonemap,
  render,  // cube map and shader (envmap scenes)
  encode,
  rendition,  // one smaller rendition: scaling and encoding
  gain_map,   // an Ultra HDR frame's gain map (its encode and the file's assembly: in encode)
  frame,      // the sum of a frame's stage times
  latency,    // from decode start to the JPEG published
};
constexpr std::array<Timing, 9> kTimings = {Timing::decode,   Timing::key,    Timing::tonemap,
                                            Timing::render,   Timing::encode, Timing::rendition,
                                            Timing::gain_map, Timing::frame,  Timing::latency};
std::string_view to_string(Timing t);

// One StageStats per Timing.
class StageTimings {
 public:
  StageStats& operator[](Timing t) { return stats_[size_t(t)]; }
  const StageStats& operator[](Timing t) const { return stats_[size_t(t)]; }

 private:
  std::array<StageStats, kTimings.size()> stats_;
};

}  // namespace hdrcast
