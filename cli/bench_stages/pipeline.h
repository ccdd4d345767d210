// The pipeline stage of `hdrcast bench`: decode, key, tone map and JPEG end to end on RLE
// sequences written to tmpfs (the sky and the real pictures, 1080p and 4K), as `soak` runs
// them, with the CPU per frame against the stages alone.
#pragma once

#include <string>
#include <vector>

#include "base/kernel_isa.h"
#include "bench_stages/pictures.h"
#include "bench_stages/report.h"

namespace hdrcast {

struct PipelineBenchSettings {
  double min_seconds = 0.25;
  KernelIsa isa = KernelIsa::scalar;
  std::vector<BenchPicture> pictures;  // real content besides the sky
  std::string kernel_why;              // how `isa` was chosen, for the report
};

std::vector<BenchRow> bench_pipeline(const PipelineBenchSettings& settings);
// The pipeline rows as their own tables: rate, CPU and shares per variant; the stages alone.
std::string pipeline_markdown(const std::vector<BenchRow>& rows);

}  // namespace hdrcast
