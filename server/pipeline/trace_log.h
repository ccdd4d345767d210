// Trace rows (docs/SPEC.md §5): the newest few thousand kept for /api/trace, and optionally
// every row written to a CSV file as it comes.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "base/error.h"

namespace hdrcast {

struct TraceRow {
  int64_t frame = 0;
  double t = 0;
  int64_t src_frame = 0;
  double key = 0, target = 0, adapted = 0, exposure = 0, out_mean = 0;
  double decode_ms = 0, key_ms = 0, tonemap_ms = 0, render_ms = 0, encode_ms = 0;
  // With PipelineOptions::stability, else NaN: the output's mean log2 display luminance
  // (codes decoded with gamma 2.2), and the global and local temporal incoherence of the
  // 11-frame window that ends with this frame (NaN until there is one).
  double out_log2_mean = NAN, incoherence = NAN, local_incoherence = NAN;
  // The same: the input frame's mean of log2(L + delta) over every pixel (the global
  // measure's input series; log2 of the key when the key is exact), and the global
  // incoherence with the key as the input series instead (the key estimator's own view).
  double in_log2_mean = NAN, key_incoherence = NAN;
};

class TraceLog {
 public:
  static constexpr const char* kCsvHeader =
      "frame,t,src_frame,key,target,adapted,exposure,out_mean,decode_ms,key_ms,tonemap_ms,render_"
      "ms,encode_ms,out_log2_mean,incoherence,local_incoherence,in_log2_mean,key_incoherence";
  explicit TraceLog(size_t keep = 3600) : rows_(keep) {}
  ~TraceLog();
  Result<void> open_csv(const std::string& path);
  void add(const TraceRow& row);
  std::vector<TraceRow> last(size_t n) const;

 private:
  mutable std::mutex mutex_;
  std::vector<TraceRow> rows_;  // a ring: nothing is allocated per row
  size_t next_ = 0;             // rows added so far
  std::FILE* csv_ = nullptr;
};

}  // namespace hdrcast
