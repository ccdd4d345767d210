// Key measurements: the double reference, exact and fast per kernel, from RGBE, subsampled,
// the SDK reduction and robust metering, on the shared 1080p frame.
#include "bench_stages/key.h"

#include <emmintrin.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <tuple>

#include "bench_stages/frames.h"
#include "key/key_meter.h"

namespace hdrcast {
namespace {

// Reads every byte once (four 16-byte loads a step, OR-ed together): no key can take less
// time than this on a frame that is not already in cache, so it is the floor for the rows.
uint32_t read_every_byte(const void* data, size_t bytes) {
  const auto* p = static_cast<const uint8_t*>(data);
  __m128i a = _mm_setzero_si128(), b = a, c = a, d = a;
  size_t i = 0;
  for (; i + 64 <= bytes; i += 64) {
    a = _mm_or_si128(a, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i)));
    b = _mm_or_si128(b, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 16)));
    c = _mm_or_si128(c, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 32)));
    d = _mm_or_si128(d, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 48)));
  }
  uint32_t rest = 0;
  for (; i < bytes; ++i) rest |= p[i];
  return uint32_t(_mm_cvtsi128_si32(_mm_or_si128(_mm_or_si128(a, b), _mm_or_si128(c, d)))) | rest;
}

}  // namespace

std::vector<BenchRow> bench_key(double min_seconds) {
  const BenchFrame& f = bench_frame_1080p();
  std::vector<BenchRow> rows;
  double ref = 0;
  auto add = [&](std::string method, std::string output, double ms, double key) {
    BenchRow r = BenchRow::make("key", std::move(method), std::move(output), f.name, f.rgb.width,
                                f.rgb.height, ms);
    r.error = std::abs(key - ref) / ref;
    r.error_kind = "rel_key";
    r.extra["key"] = key;
    rows.push_back(r);
  };
  double measured = 0;
  const double ref_ms = median_ms([&] { measured = reference_key(f.rgb); }, 5, min_seconds);
  ref = measured;
  add("reference", "float", ref_ms, ref);
  // The read floors: the time to read the float and the RGBE frame at all.
  volatile uint32_t sink = 0;
  for (const auto& [output, data, bytes] :
       {std::tuple{"float", static_cast<const void*>(f.rgb.rgb.data()),
                   f.rgb.rgb.size() * sizeof(float)},
        std::tuple{"rgbe", static_cast<const void*>(f.rgbe.bytes.data()), f.rgbe.bytes.size()}}) {
    const double ms =
        median_ms([&] { sink = sink | read_every_byte(data, bytes); }, 7, min_seconds);
    BenchRow r = BenchRow::make("key", "read-floor", output, f.name, f.rgb.width, f.rgb.height, ms);
    r.error_kind = "none";
    r.extra["bytes"] = bytes;
    r.extra["gb_s"] = double(bytes) / (ms * 1e6);
    rows.push_back(r);
  }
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
