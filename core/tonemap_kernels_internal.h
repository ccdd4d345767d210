// Shared by the tone-mapping kernel files only: the instantiation helper and the SIMD tables.
#pragma once

#include "lanes_scalar.h"
#include "tonemap_kernel.h"

namespace hdrcast {
namespace {

// The kernels of one lane type, finishing each row's remainder on the scalar lanes (the
// specification), so every instance computes every pixel the same way.
template <class V>
struct ScalarTail {
  struct Tail {
    static void float_to_rgbx(const float* rgb, uint8_t* out, int n, const ToneKernelParams& p) {
      float_to_rgbx_body<ScalarLanes, Tail>(rgb, out, n, p);
    }
    static void rgbe_to_rgbx(const uint8_t* rgbe, uint8_t* out, int n, const ToneKernelParams& p,
                             const RgbeToFloatParams& d) {
      rgbe_to_rgbx_body<ScalarLanes, Tail>(rgbe, out, n, p, d);
    }
    static void row_to_ycc(const float* rgb, uint8_t* y, int32_t* cb, int32_t* cr, int n,
                           const ToneKernelParams& p) {
      hdrcast::row_to_ycc<ScalarLanes, Tail>(rgb, y, cb, cr, n, p);
    }
  };
  static void float_to_rgbx(const float* rgb, uint8_t* out, int n, const ToneKernelParams& p) {
    float_to_rgbx_body<V, Tail>(rgb, out, n, p);
  }
  static void rgbe_to_rgbx(const uint8_t* rgbe, uint8_t* out, int n, const ToneKernelParams& p,
                           const RgbeToFloatParams& d) {
    rgbe_to_rgbx_body<V, Tail>(rgbe, out, n, p, d);
  }
  static void float_to_yuv420(const float* r0, const float* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                              uint8_t* v, int n, const ToneKernelParams& p, int32_t* scratch) {
    float_to_yuv420_body<V, Tail>(r0, r1, y0, y1, u, v, n, p, scratch);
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
