// Shared by the tone-mapping kernel files only: the instantiation helper and the SIMD tables.
#pragma once

#include "lanes_pair.h"
#include "lanes_scalar.h"
#include "tonemap_kernel.h"

namespace hdrcast {
namespace {

// The kernels of one lane type; each row's remainder runs on the scalar lanes (inside the
// bodies), so every instance computes every pixel the same way. The fast encode is one long
// chain of arithmetic, so it runs two vectors a step (lanes_pair.h), as the shader does; the
// exact encode waits on its table lookups instead, and the pairs' extra registers only spill.
// The YUV body makes the same choice (to_yuv420_body).
template <class V>
struct ToneKernelSet {
  static bool paired(const ToneKernelParams& p) { return V::width > 1 && !p.mirror && p.srgb == SrgbQuality::fast; }
  static void float_to_rgbx(const float* rgb, uint8_t* out, int n, const ToneKernelParams& p) {
    if (paired(p)) return float_to_rgbx_body<PairLanes<V>>(rgb, out, n, p);
    float_to_rgbx_body<V>(rgb, out, n, p);
  }
  static void rgbe_to_rgbx(const uint8_t* rgbe, uint8_t* out, int n, const ToneKernelParams& p,
                           const RgbeToFloatParams& d) {
    if (paired(p)) return rgbe_to_rgbx_body<PairLanes<V>>(rgbe, out, n, p, d);
    rgbe_to_rgbx_body<V>(rgbe, out, n, p, d);
  }
  static void float_to_yuv420(const float* r0, const float* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                              uint8_t* v, int n, const ToneKernelParams& p, int32_t* scratch) {
    to_yuv420_body<V>(r0, r1, y0, y1, u, v, n, p, RgbeToFloatParams{}, scratch);
  }
  static void rgbe_to_yuv420(const uint8_t* r0, const uint8_t* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                             uint8_t* v, int n, const ToneKernelParams& p, const RgbeToFloatParams& d,
                             int32_t* scratch) {
    to_yuv420_body<V>(r0, r1, y0, y1, u, v, n, p, d, scratch);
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
