// ZIP's predictor and byte split undone, scalar and SSE2 (zip_reconstruct.h).
#include "image_io/zip_reconstruct.h"

#include <emmintrin.h>

namespace hdrcast {

void undo_zip_predictor_scalar(uint8_t* t, size_t n) {
  for (size_t i = 1; i < n; ++i) t[i] = uint8_t(t[i - 1] + t[i] - 128);
}

// A prefix sum of 16 differences at a time (four shifted adds), plus the sum so far, carried
// in every lane. The carry's chain is one add a block: the next carry is this one plus the
// block's own last byte, which does not wait for the carry (the first version broadcast the
// last byte of the block's result, and ran at 5 steps a block). The first block's first byte
// is t[0] itself, not a difference.
void undo_zip_predictor_sse2(uint8_t* t, size_t n) {
  if (n == 0) return;
  const __m128i bias = _mm_set1_epi8(char(0x80));
  __m128i carry = _mm_setzero_si128();
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i));
    v = _mm_sub_epi8(v, bias);
    if (i == 0) v = _mm_insert_epi16(v, (_mm_extract_epi16(v, 0) & 0xff00) | t[0], 0);
    v = _mm_add_epi8(v, _mm_slli_si128(v, 1));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 2));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 4));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 8));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), _mm_add_epi8(v, carry));
    // The block's last byte to every lane.
    __m128i last = _mm_srli_si128(v, 15);
    last = _mm_unpacklo_epi8(last, last);
    last = _mm_shufflelo_epi16(last, 0);
    carry = _mm_add_epi8(carry, _mm_shuffle_epi32(last, 0));
  }
  for (i = i == 0 ? 1 : i; i < n; ++i) t[i] = uint8_t(t[i - 1] + t[i] - 128);
}

void interleave_zip_halves_scalar(const uint8_t* t, size_t n, uint8_t* out) {
  const uint8_t* even = t;
  const uint8_t* odd = t + (n + 1) / 2;
  size_t i = 0;
  for (; i + 1 < n; i += 2) {
    out[i] = *even++;
    out[i + 1] = *odd++;
  }
  if (i < n) out[i] = *even;
}

void interleave_zip_halves_sse2(const uint8_t* t, size_t n, uint8_t* out) {
  const uint8_t* even = t;
  const uint8_t* odd = t + (n + 1) / 2;
  const size_t pairs = n / 2;
  size_t j = 0;
  for (; j + 16 <= pairs; j += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(even + j));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(odd + j));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * j), _mm_unpacklo_epi8(a, b));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * j + 16), _mm_unpackhi_epi8(a, b));
  }
  for (; j < pairs; ++j) {
    out[2 * j] = even[j];
    out[2 * j + 1] = odd[j];
  }
  if (n % 2) out[n - 1] = even[pairs];
}

ZipReconstruct zip_reconstruct(KernelIsa isa) {
  if (isa == KernelIsa::scalar) return {undo_zip_predictor_scalar, interleave_zip_halves_scalar};
  return {undo_zip_predictor_sse2, interleave_zip_halves_sse2};
}

}  // namespace hdrcast
