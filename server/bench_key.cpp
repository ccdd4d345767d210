// Key measurements: the double reference, exact and fast per kernel, from RGBE, subsampled,
// the SDK reduction and robust metering, on the shared 1080p frame.
#include "bench_key.h"

#include <fmt/format.h>

#include <cmath>

#include "bench_frames.h"
#include "image_key.h"

namespace hdrcast {

std::vector<BenchRow> bench_key(double min_seconds) {
  const BenchFrame& f = bench_frame_1080p();
  std::vector<BenchRow> rows;
  double ref = 0;
  auto add = [&](std::string method, std::string output, double ms, double key) {
    BenchRow r = BenchRow::make("key", std::move(method), std::move(output), f.name, f.rgb.width, f.rgb.height, ms);
    r.error = std::abs(key - ref) / ref;
    r.error_kind = "rel_key";
    r.extra["key"] = key;
    rows.push_back(r);
  };
  double measured = 0;
  const double ref_ms = median_ms([&] { measured = reference_key(f.rgb); }, 5, min_seconds);
  ref = measured;
  add("reference", "float", ref_ms, ref);
  for (KernelIsa isa : supported_kernel_isas()) {
    KeyMeter meter(key_kernels(isa));
    const std::string n(to_string(isa));
    double k = 0;
    for (KeyMethod m : {KeyMethod::exact, KeyMethod::fast}) {
      KeyOptions o;
      o.method = m;
      const double ms = median_ms([&] { k = meter.measure(f.rgb, o); }, 7, min_seconds);
      add(fmt::format("{}-{}", to_string(m), n), "float", ms, k);
    }
    const double ms = median_ms([&] { k = meter.measure(f.rgbe, f.decode, {}); }, 7, min_seconds);
    add(fmt::format("rgbe-{}", n), "rgbe", ms, k);
  }
  KeyMeter best(key_kernels(best_kernel_isa()));
  double k = 0;
  for (int s : {2, 4, 8}) {
    KeyOptions o;
    o.subsample = s;
    double ms = median_ms([&] { k = best.measure(f.rgb, o); }, 7, min_seconds);
    add(fmt::format("exact-subsample{}-{}", s, to_string(best_kernel_isa())), "float", ms, k);
    ms = median_ms([&] { k = best.measure(f.rgbe, f.decode, o); }, 7, min_seconds);
    add(fmt::format("rgbe-subsample{}-{}", s, to_string(best_kernel_isa())), "rgbe", ms, k);
  }
  KeyOptions sdk;
  sdk.method = KeyMethod::sdk64;
  double sdk_ms = median_ms([&] { k = best.measure(f.rgb, sdk); }, 7, min_seconds);
  add("sdk64", "float", sdk_ms, k);
  KeyOptions robust;
  robust.ignore_dark = robust.ignore_bright = 0.01;
  const double robust_ms = median_ms([&] { k = best.measure(f.rgb, robust); }, 7, min_seconds);
  add(fmt::format("robust1%-{}", to_string(best_kernel_isa())), "float", robust_ms, k);
  rows.back().extra["note"] = "robust metering measures a different quantity on purpose";
  rows.back().error_kind = "rel_key_vs_plain_mean";
  add_speedups(rows, {"reference"});
  return rows;
}

}  // namespace hdrcast
