// AVX2 image-key kernels: the lane-templated body on Avx2Lanes, per-lane fixed-point sums.
#include "key/body.h"
#include "simd/lanes_avx2.h"

namespace hdrcast::key_avx2 {

const KeyKernels& kernels() {
  static const KeyKernels k = key_kernels_of<Avx2Lanes>(KernelIsa::avx2);
  return k;
}

}  // namespace hdrcast::key_avx2
