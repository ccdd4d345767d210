// AVX-512 tone-mapping kernels: the lane-templated body on Avx512Lanes.
#include "simd/lanes_avx512.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast::tonemap_avx512 {

const ToneKernels& kernels() {
  using K = ToneKernelSet<Avx512Lanes>;
  static const ToneKernels k{KernelIsa::avx512,  K::float_to_rgbx,  K::rgbe_to_rgbx,
                             K::float_to_yuv420, K::rgbe_to_yuv420, K::encode_srgb8};
  return k;
}

}  // namespace hdrcast::tonemap_avx512
