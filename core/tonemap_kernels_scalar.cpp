// Scalar tone-mapping kernels: the lane-templated body on one lane, the specification.
#include <algorithm>
#include <cmath>

#include "lanes_scalar.h"
#include "tonemap_kernel.h"
#include "tonemap_kernels_internal.h"

namespace hdrcast {

int srgb8_exact(float c) {
  const double x = std::clamp(double(c), 0.0, 1.0);
  const double v = x <= double(kSrgbLinearLimit) ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return int(std::floor(v * 255 + 0.5));
}

namespace {
using Scalar = ScalarTail<ScalarLanes>;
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
