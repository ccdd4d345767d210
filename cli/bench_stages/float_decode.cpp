// Float-format decode measurements (float_decode.h).
#include "bench_stages/float_decode.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <thread>

#include "base/kernel_isa.h"
#include "image_io/float_image_io.h"

namespace hdrcast {
namespace {

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) / 1e6;
}

// The largest relative difference of `a` from `b` (1 where b is 0 and a is not, or one is
// NaN and the other not).
double max_rel_difference(const FloatImage& a, const FloatImage& b) {
  if (a.rgb.size() != b.rgb.size()) return 1;
  double worst = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double x = a.rgb[i], y = b.rgb[i];
    if (std::isnan(x) || std::isnan(y)) {
      worst = std::max(worst, std::isnan(x) == std::isnan(y) ? 0.0 : 1.0);
      continue;
    }
    worst = std::max(worst, y == 0 ? (x == 0 ? 0.0 : 1.0) : std::abs(x - y) / std::abs(y));
  }
  return worst;
}

}  // namespace

std::vector<BenchRow> bench_float_decode(const std::vector<std::string>& files,
                                         double min_seconds) {
  std::vector<BenchRow> rows;
  for (const std::string& path : files) {
    FloatImage reference, out;
    FloatFrameInfo info;
    if (auto r = read_float_frame_by_openimageio(path, {}, reference); !r) {
      fmt::print(stderr, "hdrcast bench: {}\n", r.error().message);
      continue;
    }
    if (auto r = read_float_frame(path, {}, out, &info); !r) {
      fmt::print(stderr, "hdrcast bench: {}\n", r.error().message);
      continue;
    }
    const std::string input =
        fmt::format("{} ({} {})", std::filesystem::path(path).filename().string(), info.pixel_type,
                    info.compression.empty() ? "-" : info.compression);
    auto measure = [&](const std::string& method, auto&& read) {
      int runs = 0;
      const double cpu0 = process_cpu_ms();
      const double ms = median_ms(
          [&] {
            read();
            ++runs;
          },
          7, min_seconds);
      BenchRow r = BenchRow::make("decode", method, "float", input, out.width, out.height, ms);
      r.extra["cpu_ms"] = std::round((process_cpu_ms() - cpu0) / runs * 100) / 100;
      r.error = max_rel_difference(out, reference);
      r.error_kind = "max_rel_vs_openimageio";
      return r;
    };
    for (const KernelIsa isa : supported_kernel_isas()) {
      FloatReadOptions options;
      options.kernel = isa;
      BenchRow r = measure(fmt::format("hdrcast-{}", to_string(isa)),
                           [&] { (void)read_float_frame(path, options, out); });
      r.extra["threads"] = std::max(1u, std::thread::hardware_concurrency());
      r.extra["note"] = "OpenEXR's API, its chunk threads; half to float by this kernel";
      rows.push_back(r);
    }
    if (std::filesystem::path(path).extension() == ".exr") {
      // OpenEXR's own decoders under the same reader: what our chunk reader's ZIP and PIZ
      // decoding gain, everything else alike.
      FloatReadOptions options;
      options.kernel = best_kernel_isa();
      options.openexr_decoders = true;
      rows.push_back(measure("openexr", [&] { (void)read_float_frame(path, options, out); }));
      rows.back().extra["note"] =
          fmt::format("OpenEXR's C++ API and its own decoders; half to float by {}",
                      to_string(*options.kernel));
      rows.back().extra["version"] = openexr_version();
    }
    rows.push_back(
        measure("openimageio", [&] { (void)read_float_frame_by_openimageio(path, {}, out); }));
    rows.back().extra["version"] = openimageio_version();
  }
  add_speedups(rows, {"openimageio", "openexr"});
  return rows;
}

}  // namespace hdrcast
