// TraceLog: a fixed ring of rows and a buffered CSV file.
#include "pipeline/trace_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace hdrcast {

TraceLog::~TraceLog() {
  if (csv_) std::fclose(csv_);
}

Result<void> TraceLog::open_csv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f)
    return Error{ErrorCode::io,
                 fmt::format("{}: cannot write the trace: {}", path, std::strerror(errno))};
  fmt::print(f, "{}\n", kCsvHeader);
  std::lock_guard lock(mutex_);
  csv_ = f;
  return {};
}

void TraceLog::add(const TraceRow& r) {
  std::lock_guard lock(mutex_);
  rows_[next_++ % rows_.size()] = r;
  if (csv_)
    fmt::print(
        csv_,
        "{},{:.6f},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.6f},"
        "{:.6f},{:.6f},{:.6f},{:.6f}\n",
        r.frame, r.t, r.src_frame, r.key, r.target, r.adapted, r.exposure, r.out_mean, r.decode_ms,
        r.key_ms, r.tonemap_ms, r.render_ms, r.encode_ms, r.out_log2_mean, r.incoherence,
        r.local_incoherence, r.in_log2_mean, r.key_incoherence);
}

std::vector<TraceRow> TraceLog::last(size_t n) const {
  std::lock_guard lock(mutex_);
  const size_t k = std::min({n, rows_.size(), next_});
  std::vector<TraceRow> out;
  out.reserve(k);
  for (size_t i = next_ - k; i < next_; ++i) out.push_back(rows_[i % rows_.size()]);
  return out;
}

}  // namespace hdrcast
