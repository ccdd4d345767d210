// AVX2 image-key kernels: eight pixels at a time, per-lane double sums.
// Compiled with -mavx2 alone (no FMA, so the float operations match the specification).
#include <immintrin.h>

#include "key_kernels_internal.h"

namespace hdrcast::key_avx2 {
namespace {

__m256 log2_v(__m256 x, bool fast) {
  const __m256i bits = _mm256_castps_si256(x);
  __m256i e = _mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127));
  __m256 m = _mm256_castsi256_ps(_mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007fffff)),
                                                 _mm256_set1_epi32(0x3f800000)));
  const __m256 big = _mm256_cmp_ps(m, _mm256_set1_ps(kSqrt2), _CMP_GT_OQ);
  m = _mm256_blendv_ps(m, _mm256_mul_ps(m, _mm256_set1_ps(0.5f)), big);
  e = _mm256_sub_epi32(e, _mm256_castps_si256(big));
  const __m256 one = _mm256_set1_ps(1.0f);
  const __m256 t = _mm256_div_ps(_mm256_sub_ps(m, one), _mm256_add_ps(m, one));
  const __m256 t2 = _mm256_mul_ps(t, t);
  __m256 poly;
  if (fast) {
    poly = _mm256_add_ps(_mm256_set1_ps(kLog2C1), _mm256_mul_ps(t2, _mm256_set1_ps(kLog2C3)));
  } else {
    poly = _mm256_add_ps(_mm256_set1_ps(kLog2C7), _mm256_mul_ps(t2, _mm256_set1_ps(kLog2C9)));
    poly = _mm256_add_ps(_mm256_set1_ps(kLog2C5), _mm256_mul_ps(t2, poly));
    poly = _mm256_add_ps(_mm256_set1_ps(kLog2C3), _mm256_mul_ps(t2, poly));
    poly = _mm256_add_ps(_mm256_set1_ps(kLog2C1), _mm256_mul_ps(t2, poly));
  }
  return _mm256_add_ps(_mm256_cvtepi32_ps(e), _mm256_mul_ps(t, poly));
}

// Eight interleaved RGB pixels: pixels 0-3 in the low lanes, 4-7 in the high, then the SSE2
// shuffles per lane.
void deinterleave(const float* p, __m256& r, __m256& g, __m256& b) {
  const __m256 v0 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 12), 1);
  const __m256 v1 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 16), 1);
  const __m256 v2 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 20), 1);
  const __m256 t0 = _mm256_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 0, 3, 0));
  const __m256 t1 = _mm256_shuffle_ps(v1, v2, _MM_SHUFFLE(1, 0, 3, 2));
  r = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 0, 1, 0));
  const __m256 t2 = _mm256_shuffle_ps(v0, t0, _MM_SHUFFLE(3, 2, 2, 1));
  const __m256 t3 = _mm256_shuffle_ps(t1, v2, _MM_SHUFFLE(3, 2, 2, 1));
  g = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(2, 0, 2, 0));
  b = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 1, 3, 1));
}

void load_strided(const float* p, int step, __m256& r, __m256& g, __m256& b) {
  const size_t s = 3 * size_t(step);
  r = _mm256_setr_ps(p[0], p[s], p[2 * s], p[3 * s], p[4 * s], p[5 * s], p[6 * s], p[7 * s]);
  g = _mm256_setr_ps(p[1], p[s + 1], p[2 * s + 1], p[3 * s + 1], p[4 * s + 1], p[5 * s + 1],
                     p[6 * s + 1], p[7 * s + 1]);
  b = _mm256_setr_ps(p[2], p[s + 2], p[2 * s + 2], p[3 * s + 2], p[4 * s + 2], p[5 * s + 2],
                     p[6 * s + 2], p[7 * s + 2]);
}

__m256 log2_luminance(__m256 r, __m256 g, __m256 b, const KeyLumParams& p) {
  __m256 l = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(p.weights[0]), r),
                                         _mm256_mul_ps(_mm256_set1_ps(p.weights[1]), g)),
                           _mm256_mul_ps(_mm256_set1_ps(p.weights[2]), b));
  l = _mm256_min_ps(_mm256_max_ps(l, _mm256_setzero_ps()), _mm256_set1_ps(FLT_MAX));
  return log2_v(_mm256_add_ps(l, _mm256_set1_ps(p.delta)), p.fast);
}

void accumulate(__m256 v, __m256d& a, __m256d& b) {
  a = _mm256_add_pd(a, _mm256_cvtps_pd(_mm256_castps256_ps128(v)));
  b = _mm256_add_pd(b, _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)));
}

double finish(__m256d a, __m256d b) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, _mm256_add_pd(a, b));
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

double sum_log2_float(const float* rgb, int count, int step, const KeyLumParams& p) {
  __m256d a = _mm256_setzero_pd(), b = _mm256_setzero_pd();
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    __m256 r, g, bl;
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
  for (; i + 8 <= count; i += 8) {
    __m256 r, g, b;
    deinterleave(rgb + 3 * size_t(i), r, g, b);
    _mm256_storeu_ps(out + i, log2_luminance(r, g, b, p));
  }
  for (; i < count; ++i) out[i] = log2_luminance_spec(rgb + 3 * size_t(i), p);
}

double sum_log2_rgbe(const uint8_t* rgbe, int count, int step, const KeyRgbeParams& p) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256 off = _mm256_set1_ps(p.mantissa_offset);
  const __m256i pick[3] = {
      _mm256_setr_epi8(0, -1, -1, -1, 4, -1, -1, -1, 8, -1, -1, -1, 12, -1, -1, -1, 0, -1, -1, -1,
                       4, -1, -1, -1, 8, -1, -1, -1, 12, -1, -1, -1),
      _mm256_setr_epi8(1, -1, -1, -1, 5, -1, -1, -1, 9, -1, -1, -1, 13, -1, -1, -1, 1, -1, -1, -1,
                       5, -1, -1, -1, 9, -1, -1, -1, 13, -1, -1, -1),
      _mm256_setr_epi8(2, -1, -1, -1, 6, -1, -1, -1, 10, -1, -1, -1, 14, -1, -1, -1, 2, -1, -1, -1,
                       6, -1, -1, -1, 10, -1, -1, -1, 14, -1, -1, -1)};
  __m256d a = _mm256_setzero_pd(), b = _mm256_setzero_pd();
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    __m256i px;
    if (step == 1) {
      px = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rgbe + 4 * size_t(i)));
    } else {
      uint32_t w[8];
      for (int k = 0; k < 8; ++k) std::memcpy(&w[k], rgbe + 4 * (size_t(i) + size_t(k)) * size_t(step), 4);
      px = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w));
    }
    const __m256i e_raw = _mm256_srli_epi32(px, 24);
    const __m256i e = _mm256_max_epi32(e_raw, _mm256_set1_epi32(kKeyMinExponentByte));
    __m256 m[3];
    for (int c = 0; c < 3; ++c) m[c] = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_shuffle_epi8(px, pick[c])), off);
    __m256 lm = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(p.weights[0]), m[0]),
                                            _mm256_mul_ps(_mm256_set1_ps(p.weights[1]), m[1])),
                              _mm256_mul_ps(_mm256_set1_ps(p.weights[2]), m[2]));
    lm = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(e_raw, zero)), lm);
    const __m256 scale =
        _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_sub_epi32(_mm256_set1_epi32(263), e), 23));
    const __m256 x = _mm256_add_ps(lm, _mm256_mul_ps(_mm256_set1_ps(p.delta), scale));
    accumulate(_mm256_add_ps(log2_v(x, false), _mm256_cvtepi32_ps(_mm256_sub_epi32(e, _mm256_set1_epi32(136)))),
               a, b);
  }
  double sum = finish(a, b);
  for (; i < count; ++i) sum += double(log2_rgbe_spec(rgbe + 4 * size_t(i) * size_t(step), p));
  return sum;
}

}  // namespace

const KeyKernels& kernels() {
  static const KeyKernels k{KernelIsa::avx2, sum_log2_float, sum_log2_rgbe, log2_float};
  return k;
}

}  // namespace hdrcast::key_avx2
