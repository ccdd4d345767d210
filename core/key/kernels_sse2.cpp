// SSE2 image-key kernels: the lane-templated body on Sse2Lanes, per-lane fixed-point sums.
#include "key/body.h"
#include "simd/lanes_sse2.h"

namespace hdrcast::key_sse2 {

const KeyKernels& kernels() {
  static const KeyKernels k = key_kernels_of<Sse2Lanes>(KernelIsa::sse2);
  return k;
}

}  // namespace hdrcast::key_sse2
