// AVX-512 tone-mapping kernels: the lane-templated body on Avx512Lanes.
// GCC 12 at -O1 (the sanitizer builds) warns that its own intrinsics' placeholder operand
// (_mm512_undefined_epi32 in _mm512_srli_epi32, _mm512_cvtepi32_epi8) is used uninitialized:
// GCC bug 105593, nothing of ours.
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "simd/lanes_avx512.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast::tonemap_avx512 {

const ToneKernels& kernels() {
  using K = ToneKernelSet<Avx512Lanes>;
  static const ToneKernels k{KernelIsa::avx512,  K::float_to_rgbx,  K::rgbe_to_rgbx,
                             K::float_to_yuv420, K::rgbe_to_yuv420, K::encode_srgb8,
                             K::fast_is_exact};
  return k;
}

}  // namespace hdrcast::tonemap_avx512
