// AVX2 tone-mapping kernels: the lane-templated body on Avx2Lanes.
#include "simd/lanes_avx2.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast::tonemap_avx2 {

const ToneKernels& kernels() {
  using K = ToneKernelSet<Avx2Lanes>;
  static const ToneKernels k{KernelIsa::avx2,    K::float_to_rgbx,  K::rgbe_to_rgbx,
                             K::float_to_yuv420, K::rgbe_to_yuv420, K::encode_srgb8,
                             K::fast_is_exact};
  return k;
}

}  // namespace hdrcast::tonemap_avx2
