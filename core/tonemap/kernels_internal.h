// Shared by the tone-mapping kernel files only: the instantiation helper and the SIMD tables.
#pragma once

#include "simd/isa_namespace.h"
#include "simd/lanes_pair.h"
#include "simd/lanes_scalar.h"
#include "tonemap/body.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

// The kernels of one lane type; each row's remainder runs on the scalar lanes (inside the
// bodies), so every instance computes every pixel the same way. A row runs tone_chains
// vectors a step (tonemap/body.h); the YUV body makes the same choice.
template <class V>
struct ToneKernelSet {
  // Where the exact method reads the table (exact_by_table), it is also faster than the fast
  // series, so the fast method runs it there: the same codes as exact, in less time.
  static constexpr bool fast_is_exact = exact_by_table<V>();
  static ToneKernelParams as_run(const ToneKernelParams& p) {
    ToneKernelParams q = p;
    if (fast_is_exact && q.srgb == SrgbQuality::fast) q.srgb = SrgbQuality::exact;
    return q;
  }

  static void float_to_rgbx(const float* rgb, uint8_t* out, int n, const ToneKernelParams& p) {
    if (p.mirror) return float_to_rgbx_body<ToneStepLanes<V, false>>(rgb, out, n, p);
    float_to_rgbx_body<ToneStepLanes<V, true>>(rgb, out, n, as_run(p));
  }
  static void rgbe_to_rgbx(const uint8_t* rgbe, uint8_t* out, int n, const ToneKernelParams& p,
                           const RgbeToFloatParams& d) {
    if (p.mirror) return rgbe_to_rgbx_body<ToneStepLanes<V, false>>(rgbe, out, n, p, d);
    rgbe_to_rgbx_body<ToneStepLanes<V, true>>(rgbe, out, n, as_run(p), d);
  }
  static void float_to_yuv420(const float* r0, const float* r1, uint8_t* y0, uint8_t* y1,
                              uint8_t* u, uint8_t* v, int n, const ToneKernelParams& p,
                              int32_t* scratch) {
    to_yuv420_body<V>(r0, r1, y0, y1, u, v, n, as_run(p), RgbeToFloatParams{}, scratch);
  }
  static void rgbe_to_yuv420(const uint8_t* r0, const uint8_t* r1, uint8_t* y0, uint8_t* y1,
                             uint8_t* u, uint8_t* v, int n, const ToneKernelParams& p,
                             const RgbeToFloatParams& d, int32_t* scratch) {
    to_yuv420_body<V>(r0, r1, y0, y1, u, v, n, as_run(p), d, scratch);
  }
  static void encode_srgb8(const float* linear, uint8_t* codes, int n, SrgbQuality q) {
    if (q == SrgbQuality::exact || fast_is_exact)
      return encode_srgb8_body<V, ToneMode<false, true, false>>(linear, codes, n);
    encode_srgb8_body<V, ToneMode<false, false, false>>(linear, codes, n);
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE

namespace tonemap_scalar {
const ToneKernels& kernels();
}
namespace tonemap_sse2 {
const ToneKernels& kernels();
}
namespace tonemap_avx2 {
const ToneKernels& kernels();
}
namespace tonemap_avx512 {
const ToneKernels& kernels();
}

}  // namespace hdrcast
