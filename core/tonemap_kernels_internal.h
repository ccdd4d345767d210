// Shared by the tone-mapping kernel files only: the instantiation helper and the SIMD tables.
#pragma once

#include "lanes_scalar.h"
#include "tonemap_kernel.h"

namespace hdrcast {
namespace {

// The kernels of one lane type; each row's remainder runs on the scalar lanes (inside the
// bodies), so every instance computes every pixel the same way.
template <class V>
struct ToneKernelSet {
  static void float_to_rgbx(const float* rgb, uint8_t* out, int n, const ToneKernelParams& p) {
    float_to_rgbx_body<V>(rgb, out, n, p);
  }
  static void rgbe_to_rgbx(const uint8_t* rgbe, uint8_t* out, int n, const ToneKernelParams& p,
                           const RgbeToFloatParams& d) {
    rgbe_to_rgbx_body<V>(rgbe, out, n, p, d);
  }
  static void float_to_yuv420(const float* r0, const float* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                              uint8_t* v, int n, const ToneKernelParams& p, int32_t* scratch) {
    float_to_yuv420_body<V>(r0, r1, y0, y1, u, v, n, p, scratch);
  }
};

}  // namespace

namespace tone_sse2 {
const ToneKernels& kernels();
}
namespace tone_avx2 {
const ToneKernels& kernels();
}

}  // namespace hdrcast
