// SSE2 tone-mapping kernels: the lane-templated body on Sse2Lanes.
#include "simd/lanes_sse2.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast::tonemap_sse2 {

const ToneKernels& kernels() {
  using K = ToneKernelSet<Sse2Lanes>;
  static const ToneKernels k{KernelIsa::sse2,    K::float_to_rgbx,  K::rgbe_to_rgbx,
                             K::float_to_yuv420, K::rgbe_to_yuv420, K::encode_srgb8,
                             K::fast_is_exact};
  return k;
}

}  // namespace hdrcast::tonemap_sse2
