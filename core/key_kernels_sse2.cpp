// SSE2 image-key kernels: four pixels at a time, per-lane double sums.
#include <emmintrin.h>

#include "key_kernels_internal.h"

namespace hdrcast::key_sse2 {
namespace {

__m128 select(__m128 mask, __m128 a, __m128 b) {  // mask ? a : b
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

// log2_spec on four lanes, the same operations in the same order.
__m128 log2_v(__m128 x, bool fast) {
  const __m128i bits = _mm_castps_si128(x);
  __m128i e = _mm_sub_epi32(_mm_srli_epi32(bits, 23), _mm_set1_epi32(127));
  __m128 m = _mm_castsi128_ps(
      _mm_or_si128(_mm_and_si128(bits, _mm_set1_epi32(0x007fffff)), _mm_set1_epi32(0x3f800000)));
  const __m128 big = _mm_cmpgt_ps(m, _mm_set1_ps(kSqrt2));
  m = select(big, _mm_mul_ps(m, _mm_set1_ps(0.5f)), m);
  e = _mm_sub_epi32(e, _mm_castps_si128(big));  // the mask is -1 where reduced: e + 1
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 t = _mm_div_ps(_mm_sub_ps(m, one), _mm_add_ps(m, one));
  const __m128 t2 = _mm_mul_ps(t, t);
  __m128 poly;
  if (fast) {
    poly = _mm_add_ps(_mm_set1_ps(kLog2C1), _mm_mul_ps(t2, _mm_set1_ps(kLog2C3)));
  } else {
    poly = _mm_add_ps(_mm_set1_ps(kLog2C7), _mm_mul_ps(t2, _mm_set1_ps(kLog2C9)));
    poly = _mm_add_ps(_mm_set1_ps(kLog2C5), _mm_mul_ps(t2, poly));
    poly = _mm_add_ps(_mm_set1_ps(kLog2C3), _mm_mul_ps(t2, poly));
    poly = _mm_add_ps(_mm_set1_ps(kLog2C1), _mm_mul_ps(t2, poly));
  }
  return _mm_add_ps(_mm_cvtepi32_ps(e), _mm_mul_ps(t, poly));
}

// Four interleaved RGB pixels (12 floats) as r, g, b.
void deinterleave(const float* p, __m128& r, __m128& g, __m128& b) {
  const __m128 v0 = _mm_loadu_ps(p), v1 = _mm_loadu_ps(p + 4), v2 = _mm_loadu_ps(p + 8);
  const __m128 t0 = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 0, 3, 0));  // r0 r1 g1 b1
  const __m128 t1 = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(1, 0, 3, 2));  // r2 g2 b2 r3
  r = _mm_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 0, 1, 0));
  const __m128 t2 = _mm_shuffle_ps(v0, t0, _MM_SHUFFLE(3, 2, 2, 1));  // g0 b0 g1 b1
  const __m128 t3 = _mm_shuffle_ps(t1, v2, _MM_SHUFFLE(3, 2, 2, 1));  // g2 b2 g3 b3
  g = _mm_shuffle_ps(t2, t3, _MM_SHUFFLE(2, 0, 2, 0));
  b = _mm_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 1, 3, 1));
}

void load_strided(const float* p, int step, __m128& r, __m128& g, __m128& b) {
  const size_t s = 3 * size_t(step);
  r = _mm_setr_ps(p[0], p[s], p[2 * s], p[3 * s]);
  g = _mm_setr_ps(p[1], p[s + 1], p[2 * s + 1], p[3 * s + 1]);
  b = _mm_setr_ps(p[2], p[s + 2], p[2 * s + 2], p[3 * s + 2]);
}

__m128 log2_luminance(__m128 r, __m128 g, __m128 b, const KeyLumParams& p) {
  __m128 l = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(p.weights[0]), r),
                                   _mm_mul_ps(_mm_set1_ps(p.weights[1]), g)),
                        _mm_mul_ps(_mm_set1_ps(p.weights[2]), b));
  l = _mm_min_ps(_mm_max_ps(l, _mm_setzero_ps()), _mm_set1_ps(FLT_MAX));  // NaN -> 0, Inf -> max
  return log2_v(_mm_add_ps(l, _mm_set1_ps(p.delta)), p.fast);
}

void accumulate(__m128 v, __m128d& a, __m128d& b) {
  a = _mm_add_pd(a, _mm_cvtps_pd(v));
  b = _mm_add_pd(b, _mm_cvtps_pd(_mm_movehl_ps(v, v)));
}

double finish(__m128d a, __m128d b) {
  const __m128d s = _mm_add_pd(a, b);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

double sum_log2_float(const float* rgb, int count, int step, const KeyLumParams& p) {
  __m128d a = _mm_setzero_pd(), b = _mm_setzero_pd();
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    __m128 r, g, bl;
    const float* px = rgb + 3 * size_t(i) * size_t(step);
    if (step == 1) {
      deinterleave(px, r, g, bl);
    } else {
      load_strided(px, step, r, g, bl);
    }
    accumulate(log2_luminance(r, g, bl, p), a, b);
  }
  double sum = finish(a, b);
  for (; i < count; ++i) sum += double(log2_luminance_spec(rgb + 3 * size_t(i) * size_t(step), p));
  return sum;
}

void log2_float(const float* rgb, int count, const KeyLumParams& p, float* out) {
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    __m128 r, g, b;
    deinterleave(rgb + 3 * size_t(i), r, g, b);
    _mm_storeu_ps(out + i, log2_luminance(r, g, b, p));
  }
  for (; i < count; ++i) out[i] = log2_luminance_spec(rgb + 3 * size_t(i), p);
}

double sum_log2_rgbe(const uint8_t* rgbe, int count, int step, const KeyRgbeParams& p) {
  const __m128i byte_mask = _mm_set1_epi32(0xff), zero = _mm_setzero_si128();
  const __m128i min_e = _mm_set1_epi32(kKeyMinExponentByte);
  const __m128 off = _mm_set1_ps(p.mantissa_offset);
  __m128d a = _mm_setzero_pd(), b = _mm_setzero_pd();
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    __m128i px;
    if (step == 1) {
      px = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rgbe + 4 * size_t(i)));
    } else {
      uint32_t w[4];
      for (int k = 0; k < 4; ++k) std::memcpy(&w[k], rgbe + 4 * (size_t(i) + size_t(k)) * size_t(step), 4);
      px = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w));
    }
    const __m128i e_raw = _mm_srli_epi32(px, 24);
    const __m128i small = _mm_cmplt_epi32(e_raw, min_e);
    const __m128i e = _mm_or_si128(_mm_and_si128(small, min_e), _mm_andnot_si128(small, e_raw));
    const __m128 mr = _mm_add_ps(_mm_cvtepi32_ps(_mm_and_si128(px, byte_mask)), off);
    const __m128 mg = _mm_add_ps(_mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(px, 8), byte_mask)), off);
    const __m128 mb = _mm_add_ps(_mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(px, 16), byte_mask)), off);
    __m128 lm = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(p.weights[0]), mr),
                                      _mm_mul_ps(_mm_set1_ps(p.weights[1]), mg)),
                           _mm_mul_ps(_mm_set1_ps(p.weights[2]), mb));
    lm = _mm_andnot_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(e_raw, zero)), lm);  // E = 0 is black
    const __m128 scale = _mm_castsi128_ps(_mm_slli_epi32(_mm_sub_epi32(_mm_set1_epi32(263), e), 23));
    const __m128 x = _mm_add_ps(lm, _mm_mul_ps(_mm_set1_ps(p.delta), scale));
    accumulate(_mm_add_ps(log2_v(x, false), _mm_cvtepi32_ps(_mm_sub_epi32(e, _mm_set1_epi32(136)))), a, b);
  }
  double sum = finish(a, b);
  for (; i < count; ++i) sum += double(log2_rgbe_spec(rgbe + 4 * size_t(i) * size_t(step), p));
  return sum;
}

}  // namespace

const KeyKernels& kernels() {
  static const KeyKernels k{KernelIsa::sse2, sum_log2_float, sum_log2_rgbe, log2_float};
  return k;
}

}  // namespace hdrcast::key_sse2
