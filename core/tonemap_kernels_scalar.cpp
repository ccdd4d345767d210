// Scalar tone-mapping kernels: the lane-templated body on one lane, the specification.
#include <algorithm>
#include <array>
#include <cmath>

#include "lanes_scalar.h"
#include "tonemap_kernel.h"
#include "tonemap_kernels_internal.h"

namespace hdrcast {

namespace {

int srgb8_double(float c) {
  const double x = std::clamp(double(c), 0.0, 1.0);
  const double v = x <= double(kSrgbLinearLimit) ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return int(std::floor(v * 255 + 0.5));
}

// thresholds[k]: the smallest float whose correctly rounded code is k + 1 (k = 0 .. 254),
// found from the inverse curve and then checked float by float against the double curve.
std::array<float, 255> build_thresholds() {
  std::array<float, 255> t{};
  for (int k = 1; k <= 255; ++k) {
    const double v = (k - 0.5) / 255;
    const double x = v <= 12.92 * double(kSrgbLinearLimit) ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    float f = float(x);
    while (f > 0 && srgb8_double(std::nextafter(f, 0.0f)) >= k) f = std::nextafter(f, 0.0f);
    while (srgb8_double(f) < k) f = std::nextafter(f, 2.0f);
    t[size_t(k - 1)] = f;
  }
  return t;
}

}  // namespace

int srgb8_exact(float c) {
  static const std::array<float, 255> thresholds = build_thresholds();
  if (!(c > 0)) return 0;  // also NaN
  return int(std::upper_bound(thresholds.begin(), thresholds.end(), c) - thresholds.begin());
}

namespace {
using Scalar = ToneKernelSet<ScalarLanes>;
}

const ToneKernels& tone_kernels(KernelIsa isa) {
  static const ToneKernels kScalar{KernelIsa::scalar, Scalar::float_to_rgbx, Scalar::rgbe_to_rgbx,
                                   Scalar::float_to_yuv420};
  switch (isa) {
    case KernelIsa::scalar: return kScalar;
    case KernelIsa::sse2: return tone_sse2::kernels();
    case KernelIsa::avx2: return tone_avx2::kernels();
  }
  return kScalar;
}

}  // namespace hdrcast
