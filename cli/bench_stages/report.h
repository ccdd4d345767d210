// Rows of `hdrcast bench`: error against run time per stage and method, as JSON, Markdown and SVG.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hdrcast {

struct BenchRow {
  std::string stage;   // decode, key, tonemap, shade, encode, pipeline
  std::string method;  // scalar, sse2, avx2, stb_image, openimageio, memcpy, ...
  std::string output;  // float, rgbe, srgb8, yuv420, jpeg
  std::string input;   // what was measured, e.g. "sky-rle-1920x1080"
  int width = 0;
  int height = 0;
  double ms = 0;     // median per frame
  double error = 0;  // against the double-precision reference of the stage
  std::string error_kind = "max_rel";
  nlohmann::json extra = nlohmann::json::object();  // stage-specific fields

  static BenchRow make(std::string stage, std::string method, std::string output, std::string input,
                       int width, int height, double ms);
  double mpx_s() const { return ms > 0 ? double(width) * double(height) / (ms * 1e3) : 0; }
  nlohmann::json to_json() const;
};

// Median wall time of one call of `fn` in milliseconds, after one warm-up call; at least
// `min_runs` calls and at least `min_seconds` in total, at most `max_runs`.
double median_ms(const std::function<void()>& fn, int min_runs = 7, double min_seconds = 0.25,
                 int max_runs = 400);

// Fills each row's "x_<method>" ratios: how many times faster it is than each named baseline
// method measured on the same stage, input and output.
void add_speedups(std::vector<BenchRow>& rows, const std::vector<std::string>& baselines);

// Largest and mean absolute difference of two RGBX8 frames over R, G and B (X left out).
struct ByteDiff {
  int max = 0;
  double mean = 0;
};
ByteDiff diff_rgbx8(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

std::string bench_markdown(const std::vector<BenchRow>& rows);
// Error against time, log-log, one panel per stage; exact rows sit on the bottom line and the
// methods on the Pareto front are joined and labelled.
std::string bench_svg(const std::vector<BenchRow>& rows);

}  // namespace hdrcast
