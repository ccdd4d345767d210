// AVX2 RGBE kernels: the lane-templated body (rgbe/body.h) on Avx2Lanes, 32 bytes a vector.
#include "rgbe/body.h"
#include "simd/lanes_avx2.h"

namespace hdrcast::rgbe_avx2 {

const RgbeKernels& kernels() {
  static const RgbeKernels k = rgbe_kernels_of<Avx2Lanes>(KernelIsa::avx2);
  return k;
}

}  // namespace hdrcast::rgbe_avx2
