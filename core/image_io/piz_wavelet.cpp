// PIZ's wavelet undone, scalar and SSE2 (piz_wavelet.h). The SSE2 twin runs the finest level,
// three quarters of the work, eight values a row at a time where the values are adjacent (ox 1);
// every other level and the odd last column and row are the scalar code's.
#include "image_io/piz_wavelet.h"

#include <emmintrin.h>

#include <cstddef>

namespace hdrcast {
namespace {

// One step undone, exact: l the rounded-down mean, h the difference, of 14-bit values.
inline void undo_step14(uint16_t l, uint16_t h, uint16_t& a, uint16_t& b) {
  const int hs = int16_t(h);
  const int ai = int16_t(l) + (hs & 1) + (hs >> 1);
  a = uint16_t(int16_t(ai));
  b = uint16_t(int16_t(ai - hs));
}

// The same modulo 2^16, for values of all 16 bits.
inline void undo_step16(uint16_t l, uint16_t h, uint16_t& a, uint16_t& b) {
  const int m = l, d = h;
  const int bb = (m - (d >> 1)) & 0xffff;
  a = uint16_t((d + bb - 0x8000) & 0xffff);
  b = uint16_t(bb);
}

template <bool k14>
inline void undo_step(uint16_t l, uint16_t h, uint16_t& a, uint16_t& b) {
  if (k14)
    undo_step14(l, h, a, b);
  else
    undo_step16(l, h, a, b);
}

// Level `p` (the distance between a quad's values, in values) over the plane: the quads, then
// the odd column and the odd row. With `skip_quads` the quads are left to the caller.
template <bool k14>
void undo_level(uint16_t* in, int nx, ptrdiff_t ox, int ny, ptrdiff_t oy, int p, bool skip_quads) {
  const int p2 = 2 * p;
  const ptrdiff_t ox1 = ox * p, oy1 = oy * p;
  int y = 0;
  for (; y + p2 <= ny; y += p2) {
    uint16_t* row = in + oy * y;
    int x = 0;
    for (; x + p2 <= nx; x += p2) {
      if (skip_quads) continue;
      uint16_t* p00 = row + ox * x;
      uint16_t *p01 = p00 + ox1, *p10 = p00 + oy1, *p11 = p10 + ox1;
      uint16_t i00, i01, i10, i11;
      undo_step<k14>(*p00, *p10, i00, i10);
      undo_step<k14>(*p01, *p11, i01, i11);
      undo_step<k14>(i00, i01, *p00, *p01);
      undo_step<k14>(i10, i11, *p10, *p11);
    }
    if (nx & p) {  // the odd column, in this band of rows
      uint16_t* p00 = row + ox * x;
      uint16_t i00;
      undo_step<k14>(*p00, p00[oy1], i00, p00[oy1]);
      *p00 = i00;
    }
  }
  if (ny & p) {  // the odd row
    uint16_t* row = in + oy * y;
    for (int x = 0; x + p2 <= nx; x += p2) {
      uint16_t* p00 = row + ox * x;
      uint16_t i00;
      undo_step<k14>(*p00, p00[ox1], i00, p00[ox1]);
      *p00 = i00;
    }
  }
}

// The coarsest level's distance: half the largest power of two no greater than the smaller side.
int coarsest_level(int nx, int ny) {
  const int n = nx < ny ? nx : ny;
  int p = 1;
  while (p <= n) p <<= 1;
  return p >> 2;
}

template <bool k14>
void undo_scalar(uint16_t* in, int nx, int ox, int ny, int oy) {
  for (int p = coarsest_level(nx, ny); p >= 1; p >>= 1)
    undo_level<k14>(in, nx, ox, ny, oy, p, false);
}

// Eight lanes of undo_step14 / undo_step16: a from (l, h) into l, b into h.
template <bool k14>
inline void undo_lanes(__m128i& l, __m128i& h) {
  if (k14) {
    const __m128i a =
        _mm_add_epi16(_mm_add_epi16(l, _mm_and_si128(h, _mm_set1_epi16(1))), _mm_srai_epi16(h, 1));
    h = _mm_sub_epi16(a, h);
    l = a;
  } else {
    const __m128i b = _mm_sub_epi16(l, _mm_srli_epi16(h, 1));
    l = _mm_add_epi16(_mm_add_epi16(h, b), _mm_set1_epi16(int16_t(0x8000)));
    h = b;
  }
}

// The finest level's quads of rows y and y + 1 for x in [0, nx & ~7): the vertical steps lane by
// lane, then the horizontal ones between each even lane and the odd one after it, done in the
// low halves of 32-bit lanes.
template <bool k14>
inline void undo_finest_rows(uint16_t* r0, uint16_t* r1, int nx) {
  const __m128i low = _mm_set1_epi32(0xffff);
  for (int x = 0; x + 8 <= nx; x += 8) {
    __m128i top = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r0 + x));
    __m128i bottom = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r1 + x));
    undo_lanes<k14>(top, bottom);
    for (__m128i* v : {&top, &bottom}) {
      __m128i even = _mm_and_si128(*v, low), odd = _mm_srli_epi32(*v, 16);
      undo_lanes<k14>(even, odd);
      *v = _mm_or_si128(_mm_and_si128(even, low), _mm_slli_epi32(odd, 16));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(r0 + x), top);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(r1 + x), bottom);
  }
}

template <bool k14>
void undo_sse2(uint16_t* in, int nx, int ox, int ny, int oy) {
  for (int p = coarsest_level(nx, ny); p >= 2; p >>= 1)
    undo_level<k14>(in, nx, ox, ny, oy, p, false);
  if (nx < 2 || ny < 2) return;
  if (ox != 1) {
    undo_level<k14>(in, nx, ox, ny, oy, 1, false);
    return;
  }
  const int vector_end = nx & ~7;
  for (int y = 0; y + 2 <= ny; y += 2) {
    uint16_t* r0 = in + ptrdiff_t(oy) * y;
    uint16_t* r1 = r0 + oy;
    undo_finest_rows<k14>(r0, r1, nx);
    for (int x = vector_end; x + 2 <= nx; x += 2) {
      uint16_t i00, i01, i10, i11;
      undo_step<k14>(r0[x], r1[x], i00, i10);
      undo_step<k14>(r0[x + 1], r1[x + 1], i01, i11);
      undo_step<k14>(i00, i01, r0[x], r0[x + 1]);
      undo_step<k14>(i10, i11, r1[x], r1[x + 1]);
    }
  }
  undo_level<k14>(in, nx, ox, ny, oy, 1, true);  // the odd column and row
}

}  // namespace

void undo_piz_wavelet_scalar(uint16_t* in, int nx, int ox, int ny, int oy, uint16_t max_value) {
  if (max_value < (1 << 14))
    undo_scalar<true>(in, nx, ox, ny, oy);
  else
    undo_scalar<false>(in, nx, ox, ny, oy);
}

void undo_piz_wavelet_sse2(uint16_t* in, int nx, int ox, int ny, int oy, uint16_t max_value) {
  if (max_value < (1 << 14))
    undo_sse2<true>(in, nx, ox, ny, oy);
  else
    undo_sse2<false>(in, nx, ox, ny, oy);
}

PizWaveletKernel piz_wavelet_kernel(KernelIsa isa) {
  return isa == KernelIsa::scalar ? undo_piz_wavelet_scalar : undo_piz_wavelet_sse2;
}

}  // namespace hdrcast
