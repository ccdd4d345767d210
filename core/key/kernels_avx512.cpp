// AVX-512 image-key kernels: the lane-templated body on Avx512Lanes, per-lane fixed-point sums.
#include "key/body.h"
#include "simd/lanes_avx512.h"

namespace hdrcast::key_avx512 {

const KeyKernels& kernels() {
  static const KeyKernels k = key_kernels_of<Avx512Lanes>(KernelIsa::avx512);
  return k;
}

}  // namespace hdrcast::key_avx512
