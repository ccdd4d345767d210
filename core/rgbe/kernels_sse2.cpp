// SSE2 RGBE kernels: the lane-templated body (rgbe/body.h) on Sse2Lanes, 16 bytes a vector.
#include "rgbe/body.h"
#include "simd/lanes_sse2.h"

namespace hdrcast::rgbe_sse2 {

const RgbeKernels& kernels() {
  static const RgbeKernels k = rgbe_kernels_of<Sse2Lanes>(KernelIsa::sse2);
  return k;
}

}  // namespace hdrcast::rgbe_sse2
