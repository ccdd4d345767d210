// libFuzzer target `rgbe`: the RGBE header and scanline decoder on arbitrary bytes, to RGBE
// bytes and to float in both conventions, and differentially: the scalar and the best SIMD
// kernels must agree on success, on the error and on every output byte.
#include <cstdint>
#include <cstring>
#include <span>

#include "rgbe/decoder.h"

using namespace hdrcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // A bomb check runs before any allocation; these limits keep a run's memory small too.
  const DecodeLimits limits{4096, 4096, uint64_t(1) << 22};
  static RgbeDecoder scalar(rgbe_kernels(KernelIsa::scalar), limits);
  static RgbeDecoder simd(rgbe_kernels(best_kernel_isa()), limits);
  const std::span<const uint8_t> file(data, size);

  RgbeImage a, b;
  const auto ra = scalar.decode(file, "fuzz", a), rb = simd.decode(file, "fuzz", b);
  if (ra.ok() != rb.ok()) __builtin_trap();
  if (!ra.ok() && ra.error().message != rb.error().message) __builtin_trap();
  if (ra.ok()) {
    if (a.width != b.width || a.height != b.height || a.bytes != b.bytes) __builtin_trap();
    if (a.bytes.size() != a.pixel_count() * 4) __builtin_trap();
  }

  FloatDecodeOptions options;
  options.convention = size % 2 ? RgbeConvention::rgbe : RgbeConvention::radiance;
  options.raw = size % 3 == 0;
  FloatImage fa, fb;
  const auto fra = scalar.decode(file, "fuzz", fa, options),
             frb = simd.decode(file, "fuzz", fb, options);
  if (fra.ok() != ra.ok() || frb.ok() != ra.ok()) __builtin_trap();
  if (fra.ok() && (fa.rgb.size() != fb.rgb.size() ||
                   std::memcmp(fa.rgb.data(), fb.rgb.data(), fa.rgb.size() * sizeof(float)) != 0))
    __builtin_trap();
  return 0;
}
