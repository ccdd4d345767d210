// SSE2 RGBE kernels: 16-byte run and literal stores, marker search, interleave, exact floats.
#include <emmintrin.h>

#include <cstring>

#include "rgbe/kernels_internal.h"

namespace hdrcast::rgbe_sse2 {
namespace {

// A code covers at most 128 bytes, so every run and literal stores exactly 128 (eight
// stores, no trip count to mispredict); dst has room (count + kRleStoreSlack). Near the end
// of the input, literals copy exactly.
struct Store128 {
  static void run(uint8_t* d, uint8_t v, int) {
    const __m128i vv = _mm_set1_epi8(char(v));
    __m128i* o = reinterpret_cast<__m128i*>(d);
    for (int k = 0; k < 8; ++k) _mm_storeu_si128(o + k, vv);
  }
  static void literal(uint8_t* d, const uint8_t* s, int n, const uint8_t* end) {
    if (end - s >= 128) {
      const __m128i* i = reinterpret_cast<const __m128i*>(s);
      __m128i* o = reinterpret_cast<__m128i*>(d);
      for (int k = 0; k < 8; ++k) _mm_storeu_si128(o + k, _mm_loadu_si128(i + k));
    } else {
      std::memcpy(d, s, size_t(n));
    }
  }
  // The next byte 128 times (run = 1) or the 128 bytes from s (run = 0), by masks.
  static void run_or_literal(uint8_t* d, const uint8_t* s, unsigned run) {
    const __m128i* in = reinterpret_cast<const __m128i*>(s);
    const __m128i fill = _mm_set1_epi8(char(s[0]));
    const __m128i is_run = _mm_set1_epi8(char(-int(run)));
    const __m128i fill_where_run = _mm_and_si128(is_run, fill);
    __m128i* o = reinterpret_cast<__m128i*>(d);
    for (int k = 0; k < 8; ++k)
      _mm_storeu_si128(
          o + k, _mm_or_si128(fill_where_run, _mm_andnot_si128(is_run, _mm_loadu_si128(in + k))));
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
  const __m128i ones = _mm_set1_epi8(1);
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 4 * i));
    // A nibble of the mask is one pixel; R, G, B equal to 1 make it 0b0111.
    const unsigned m = unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, ones))) & 0x7777u;
    const unsigned hit = (m + 0x1111u) & 0x8888u;
    if (hit != 0) {
      const int first = __builtin_ctz(hit) / 4;
      std::memcpy(dst + 4 * i, src + 4 * i, size_t(first) * 4);
      return i + first;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 4 * i), v);
  }
  return copy_until_repeat_marker_from(src, dst, i, count);
}

// Streaming: stores that go to memory without first reading the line into the cache (movntdq),
// where dst is 16-byte aligned (a frame row); the caller fences before other threads read it.
template <bool Streaming>
void interleave_planes_with(const uint8_t* r, const uint8_t* g, const uint8_t* b, const uint8_t* e,
                            uint8_t* dst, int count) {
  const auto store = [](__m128i* o, __m128i v) {
    if constexpr (Streaming) {
      _mm_stream_si128(o, v);
    } else {
      _mm_storeu_si128(o, v);
    }
  };
  int i = 0;
  for (; i + 16 <= count; i += 16) {
    const __m128i vr = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + i));
    const __m128i vg = _mm_loadu_si128(reinterpret_cast<const __m128i*>(g + i));
    const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + i));
    const __m128i ve = _mm_loadu_si128(reinterpret_cast<const __m128i*>(e + i));
    const __m128i rg_lo = _mm_unpacklo_epi8(vr, vg);
    const __m128i rg_hi = _mm_unpackhi_epi8(vr, vg);
    const __m128i be_lo = _mm_unpacklo_epi8(vb, ve);
    const __m128i be_hi = _mm_unpackhi_epi8(vb, ve);
    __m128i* out = reinterpret_cast<__m128i*>(dst + 4 * i);
    store(out + 0, _mm_unpacklo_epi16(rg_lo, be_lo));
    store(out + 1, _mm_unpackhi_epi16(rg_lo, be_lo));
    store(out + 2, _mm_unpacklo_epi16(rg_hi, be_hi));
    store(out + 3, _mm_unpackhi_epi16(rg_hi, be_hi));
  }
  interleave_planes_from(r, g, b, e, dst, i, count);
}

void rgbe_to_float(const uint8_t* src, float* dst, int count, const RgbeToFloatParams& p) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i byte_mask = _mm_set1_epi32(0xff);
  const __m128i smallest = _mm_set1_epi32(kSmallestNormalExponentByte);
  const __m128i exponent_offset = _mm_set1_epi32(127 - kRgbeExponentBias);
  const __m128 offset = _mm_set1_ps(p.mantissa_offset);
  const __m128 scale[3] = {_mm_set1_ps(p.scale[0]), _mm_set1_ps(p.scale[1]),
                           _mm_set1_ps(p.scale[2])};
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    const __m128i px = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 4 * i));
    const __m128i e = _mm_srli_epi32(px, 24);
    const __m128i e_zero = _mm_cmpeq_epi32(e, zero);
    if (_mm_movemask_epi8(_mm_andnot_si128(e_zero, _mm_cmplt_epi32(e, smallest))) != 0) {
      for (int k = 0; k < 4; ++k) rgbe_pixel_to_float(src + 4 * (i + k), dst + 3 * (i + k), p);
      continue;  // a subnormal scale: the specification's route
    }
    // 2^(E - 136) from its exponent bits; 0 where E = 0.
    const __m128 f = _mm_castsi128_ps(
        _mm_andnot_si128(e_zero, _mm_slli_epi32(_mm_add_epi32(e, exponent_offset), 23)));
    __m128 ch[3];
    for (int c = 0; c < 3; ++c) {
      const __m128i m = _mm_and_si128(c == 0 ? px : _mm_srli_epi32(px, 8 * c), byte_mask);
      ch[c] = _mm_mul_ps(_mm_add_ps(_mm_cvtepi32_ps(m), offset), f);  // exact
      if (p.scaled) ch[c] = _mm_mul_ps(ch[c], scale[c]);
    }
    // Four pixels of r, g, b to r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3.
    const __m128 rg_lo = _mm_unpacklo_ps(ch[0], ch[1]);                      // r0 g0 r1 g1
    const __m128 rg_hi = _mm_unpackhi_ps(ch[0], ch[1]);                      // r2 g2 r3 g3
    const __m128 x = _mm_shuffle_ps(ch[2], rg_lo, _MM_SHUFFLE(3, 2, 1, 0));  // b0 b1 r1 g1
    const __m128 y = _mm_shuffle_ps(ch[2], rg_hi, _MM_SHUFFLE(3, 2, 3, 2));  // b2 b3 r3 g3
    float* out = dst + 3 * i;
    _mm_storeu_ps(out + 0, _mm_shuffle_ps(rg_lo, x, _MM_SHUFFLE(2, 0, 1, 0)));
    _mm_storeu_ps(out + 4, _mm_shuffle_ps(x, rg_hi, _MM_SHUFFLE(1, 0, 1, 3)));
    _mm_storeu_ps(out + 8, _mm_shuffle_ps(y, y, _MM_SHUFFLE(1, 3, 2, 0)));
  }
  rgbe_to_float_from(src, dst, i, count, p);
}

}  // namespace

const RgbeKernels& kernels() {
  static const RgbeKernels k{KernelIsa::sse2,
                             expand_rle_channel,
                             expand_rle_channel_branch_free,
                             copy_until_repeat_marker,
                             interleave_planes_with<false>,
                             interleave_streaming_where_aligned<16, interleave_planes_with<true>,
                                                                interleave_planes_with<false>>,
                             rgbe_to_float};
  return k;
}

}  // namespace hdrcast::rgbe_sse2
