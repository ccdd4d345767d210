// AVX2 RGBE kernels: 32-byte runs and literals, 8-pixel marker search, interleave and float build.
// Compiled with -mavx2 -mfma alone; every helper it instantiates has internal linkage, so no
// AVX2 code can stand in for another file's copy.
#include <immintrin.h>

#include <cstring>

#include "rgbe/kernels_internal.h"

namespace hdrcast::rgbe_avx2 {
namespace {

// A code covers at most 128 bytes, so every run and literal stores exactly 128: the same
// four stores each time, and no trip count for the branch predictor to miss. dst has room
// for that (count + kRleStoreSlack); near the end of the input, literals copy exactly.
struct Store128 {
  static void run(uint8_t* d, uint8_t v, int) {
    const __m256i vv = _mm256_set1_epi8(char(v));
    __m256i* o = reinterpret_cast<__m256i*>(d);
    _mm256_storeu_si256(o + 0, vv);
    _mm256_storeu_si256(o + 1, vv);
    _mm256_storeu_si256(o + 2, vv);
    _mm256_storeu_si256(o + 3, vv);
  }
  static void literal(uint8_t* d, const uint8_t* s, int n, const uint8_t* end) {
    if (end - s >= 128) {
      const __m256i* i = reinterpret_cast<const __m256i*>(s);
      __m256i* o = reinterpret_cast<__m256i*>(d);
      _mm256_storeu_si256(o + 0, _mm256_loadu_si256(i + 0));
      _mm256_storeu_si256(o + 1, _mm256_loadu_si256(i + 1));
      _mm256_storeu_si256(o + 2, _mm256_loadu_si256(i + 2));
      _mm256_storeu_si256(o + 3, _mm256_loadu_si256(i + 3));
    } else {
      std::memcpy(d, s, size_t(n));
    }
  }
  // The next byte 128 times (run = 1) or the 128 bytes from s (run = 0), by a blend.
  static void run_or_literal(uint8_t* d, const uint8_t* s, unsigned run) {
    const __m256i* in = reinterpret_cast<const __m256i*>(s);
    const __m256i fill = _mm256_set1_epi8(char(s[0]));
    const __m256i is_run = _mm256_set1_epi8(char(-int(run)));
    __m256i* o = reinterpret_cast<__m256i*>(d);
    for (int k = 0; k < 4; ++k)
      _mm256_storeu_si256(o + k, _mm256_blendv_epi8(_mm256_loadu_si256(in + k), fill, is_run));
  }
};

const uint8_t* expand_rle_channel(const uint8_t* src, const uint8_t* end, uint8_t* dst, int count,
                                  RleFault* fault) {
  return expand_rle_channel_with<Store128>(src, end, dst, count, fault);
}

const uint8_t* expand_rle_channel_branch_free(const uint8_t* src, const uint8_t* end, uint8_t* dst,
                                              int count, RleFault* fault) {
  return expand_rle_channel_with<Store128, true>(src, end, dst, count, fault);
}

int copy_until_repeat_marker(const uint8_t* src, uint8_t* dst, int count) {
  const __m256i ones = _mm256_set1_epi8(1);
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + 4 * i));
    const uint32_t m = uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(v, ones))) & 0x77777777u;
    const uint32_t hit = (m + 0x11111111u) & 0x88888888u;
    if (hit != 0) {
      const int first = __builtin_ctz(hit) / 4;
      std::memcpy(dst + 4 * i, src + 4 * i, size_t(first) * 4);
      return i + first;
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 4 * i), v);
  }
  return copy_until_repeat_marker_from(src, dst, i, count);
}

// Streaming: stores that go to memory without first reading the line into the cache (vmovntdq),
// where dst is 32-byte aligned (a frame row); the caller fences before other threads read it.
template <bool Streaming>
void interleave_planes_with(const uint8_t* r, const uint8_t* g, const uint8_t* b, const uint8_t* e,
                            uint8_t* dst, int count) {
  const auto store = [](__m256i* o, __m256i v) {
    if constexpr (Streaming) {
      _mm256_stream_si256(o, v);
    } else {
      _mm256_storeu_si256(o, v);
    }
  };
  int i = 0;
  for (; i + 32 <= count; i += 32) {
    const __m256i vr = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + i));
    const __m256i vg = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g + i));
    const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + i));
    const __m256i ve = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(e + i));
    const __m256i rg_lo = _mm256_unpacklo_epi8(vr, vg);  // pixels 0-7 | 16-23
    const __m256i rg_hi = _mm256_unpackhi_epi8(vr, vg);  // pixels 8-15 | 24-31
    const __m256i be_lo = _mm256_unpacklo_epi8(vb, ve);
    const __m256i be_hi = _mm256_unpackhi_epi8(vb, ve);
    const __m256i a = _mm256_unpacklo_epi16(rg_lo, be_lo);   // 0-3 | 16-19
    const __m256i bq = _mm256_unpackhi_epi16(rg_lo, be_lo);  // 4-7 | 20-23
    const __m256i c = _mm256_unpacklo_epi16(rg_hi, be_hi);   // 8-11 | 24-27
    const __m256i d = _mm256_unpackhi_epi16(rg_hi, be_hi);   // 12-15 | 28-31
    __m256i* out = reinterpret_cast<__m256i*>(dst + 4 * i);
    store(out + 0, _mm256_permute2x128_si256(a, bq, 0x20));
    store(out + 1, _mm256_permute2x128_si256(c, d, 0x20));
    store(out + 2, _mm256_permute2x128_si256(a, bq, 0x31));
    store(out + 3, _mm256_permute2x128_si256(c, d, 0x31));
  }
  interleave_planes_from(r, g, b, e, dst, i, count);
}

void rgbe_to_float(const uint8_t* src, float* dst, int count, const RgbeToFloatParams& p) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i smallest = _mm256_set1_epi32(kSmallestNormalExponentByte);
  const __m256i exponent_offset = _mm256_set1_epi32(127 - kRgbeExponentBias);
  const __m256 offset = _mm256_set1_ps(p.mantissa_offset);
  const __m256 scale[3] = {_mm256_set1_ps(p.scale[0]), _mm256_set1_ps(p.scale[1]),
                           _mm256_set1_ps(p.scale[2])};
  // Byte c of each pixel into the low byte of its 32-bit lane (-1 zeroes a byte).
  const __m256i pick[3] = {
      _mm256_setr_epi8(0, -1, -1, -1, 4, -1, -1, -1, 8, -1, -1, -1, 12, -1, -1, -1, 0, -1, -1, -1,
                       4, -1, -1, -1, 8, -1, -1, -1, 12, -1, -1, -1),
      _mm256_setr_epi8(1, -1, -1, -1, 5, -1, -1, -1, 9, -1, -1, -1, 13, -1, -1, -1, 1, -1, -1, -1,
                       5, -1, -1, -1, 9, -1, -1, -1, 13, -1, -1, -1),
      _mm256_setr_epi8(2, -1, -1, -1, 6, -1, -1, -1, 10, -1, -1, -1, 14, -1, -1, -1, 2, -1, -1, -1,
                       6, -1, -1, -1, 10, -1, -1, -1, 14, -1, -1, -1)};
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256i px = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + 4 * i));
    const __m256i e = _mm256_srli_epi32(px, 24);
    const __m256i e_zero = _mm256_cmpeq_epi32(e, zero);
    if (_mm256_movemask_epi8(_mm256_andnot_si256(e_zero, _mm256_cmpgt_epi32(smallest, e))) != 0) {
      for (int k = 0; k < 8; ++k) rgbe_pixel_to_float(src + 4 * (i + k), dst + 3 * (i + k), p);
      continue;  // a subnormal scale: the specification's route
    }
    const __m256 f = _mm256_castsi256_ps(
        _mm256_andnot_si256(e_zero, _mm256_slli_epi32(_mm256_add_epi32(e, exponent_offset), 23)));
    __m256 ch[3];
    for (int c = 0; c < 3; ++c) {
      const __m256 m = _mm256_cvtepi32_ps(_mm256_shuffle_epi8(px, pick[c]));
      ch[c] = _mm256_mul_ps(_mm256_add_ps(m, offset), f);  // exact
      if (p.scaled) ch[c] = _mm256_mul_ps(ch[c], scale[c]);
    }
    // Per 128-bit lane as in SSE2, then the lanes put in pixel order.
    const __m256 rg_lo = _mm256_unpacklo_ps(ch[0], ch[1]);
    const __m256 rg_hi = _mm256_unpackhi_ps(ch[0], ch[1]);
    const __m256 x = _mm256_shuffle_ps(ch[2], rg_lo, _MM_SHUFFLE(3, 2, 1, 0));
    const __m256 y = _mm256_shuffle_ps(ch[2], rg_hi, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 v0 = _mm256_shuffle_ps(rg_lo, x, _MM_SHUFFLE(2, 0, 1, 0));
    const __m256 v1 = _mm256_shuffle_ps(x, rg_hi, _MM_SHUFFLE(1, 0, 1, 3));
    const __m256 v2 = _mm256_shuffle_ps(y, y, _MM_SHUFFLE(1, 3, 2, 0));
    float* out = dst + 3 * i;
    _mm256_storeu_ps(out + 0, _mm256_permute2f128_ps(v0, v1, 0x20));
    _mm256_storeu_ps(out + 8, _mm256_permute2f128_ps(v2, v0, 0x30));
    _mm256_storeu_ps(out + 16, _mm256_permute2f128_ps(v1, v2, 0x31));
  }
  rgbe_to_float_from(src, dst, i, count, p);
}

}  // namespace

const RgbeKernels& kernels() {
  static const RgbeKernels k{KernelIsa::avx2,
                             expand_rle_channel,
                             expand_rle_channel_branch_free,
                             copy_until_repeat_marker,
                             interleave_planes_with<false>,
                             interleave_streaming_where_aligned<32, interleave_planes_with<true>,
                                                                interleave_planes_with<false>>,
                             rgbe_to_float};
  return k;
}

}  // namespace hdrcast::rgbe_avx2
