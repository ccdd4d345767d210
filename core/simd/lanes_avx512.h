// Sixteen-lane AVX-512 (F, BW, DQ) vectors for the lane-templated kernels. Masks are k
// registers; every operation rounds as the scalar lanes do, except fused_mul_add, which only
// steps whose results do not depend on its rounding may use. For AVX-512 kernel files only.
#pragma once

#include <immintrin.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "simd/isa_namespace.h"
#include "simd/lanes_avx2.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

// Which pixel Avx512Lanes::load_rgb_unordered puts in lane i of channel c's blended plane:
// the one of the three 16-float loads with channel c in that lane.
constexpr int avx512_unordered_pixel(int c, int i) {
  for (int j = 0; j < 3; ++j)
    if ((16 * j + i) % 3 == c) return (16 * j + i) / 3;
  return -1;
}
// The permute that moves channel c's plane into the pixel order of the r plane.
constexpr std::array<int32_t, 16> avx512_unordered_index(int c) {
  std::array<int32_t, 16> index{};
  for (int i = 0; i < 16; ++i) index[size_t(i)] = (3 * avx512_unordered_pixel(0, i) + c) % 16;
  return index;
}
// The permute that puts words in r's pixel order back into pixel order: lane k takes the
// lane that holds pixel k.
constexpr std::array<int32_t, 16> avx512_pixel_order_index() {
  std::array<int32_t, 16> index{};
  for (int i = 0; i < 16; ++i) index[size_t(avx512_unordered_pixel(0, i))] = i;
  return index;
}

// The permutex2var indices that take, from two vectors of 32 pixels' words (in pixel order, or
// in load_rgb_unordered's lane order when `unordered`), pixel 2c + `odd` into lane c.
constexpr std::array<int32_t, 16> avx512_block_index(bool unordered, int odd) {
  std::array<int32_t, 16> index{};
  const auto lane_of = avx512_pixel_order_index();
  for (int c = 0; c < 16; ++c) {
    const int pixel = 2 * c + odd;
    const int lane = unordered ? lane_of[size_t(pixel % 16)] : pixel % 16;
    index[size_t(c)] = lane + (pixel / 16) * 16;
  }
  return index;
}

struct Avx512Lanes {
  static constexpr int width = 16;
  static constexpr bool reference = false;
  static constexpr bool permute16 = true;  // a 16-entry table is one vpermps (lookup16)
  using F = __m512;
  using I = __m512i;
  using M = __mmask16;

  static F set(float v) { return _mm512_set1_ps(v); }
  static I seti(int32_t v) { return _mm512_set1_epi32(v); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F div(F a, F b) { return _mm512_div_ps(a, b); }
  // a b + c rounded once (vfmadd): not what the scalar lanes compute, so only for steps whose
  // output is the same either way (the exact sRGB series, whose guard absorbs it).
  static F fused_mul_add(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }  // minps: b when either is NaN
  static F max(F a, F b) { return _mm512_max_ps(a, b); }
  static M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static M le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  static M and_m(M a, M b) { return M(a & b); }
  static M or_m(M a, M b) { return M(a | b); }
  static M andnot_m(M a, M b) { return M(~a & b); }
  static int movemask(M m) { return int(m); }
  static bool any(M m) { return m != 0; }
  static F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }
  static I select_i(M m, I a, I b) { return _mm512_mask_blend_epi32(m, b, a); }
  static I bits(F a) { return _mm512_castps_si512(a); }
  static F from_bits(I i) { return _mm512_castsi512_ps(i); }
  static I srl(I a, int n) { return _mm512_srli_epi32(a, unsigned(n)); }
  static I sra(I a, int n) { return _mm512_srai_epi32(a, unsigned(n)); }
  // m in [1, 2) of positive normal x = m 2^e: one vgetmantps (other x: some finite value or 1).
  static F mantissa(F x) { return _mm512_getmant_ps(x, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero); }
  static I sll(I a, int n) { return _mm512_slli_epi32(a, unsigned(n)); }
  static I andi(I a, I b) { return _mm512_and_si512(a, b); }
  static I ori(I a, I b) { return _mm512_or_si512(a, b); }
  static I xori(I a, I b) { return _mm512_xor_si512(a, b); }
  static I addi(I a, I b) { return _mm512_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm512_sub_epi32(a, b); }
  static I maxi(I a, I b) { return _mm512_max_epi32(a, b); }
  static I subs_u8(I a, I b) { return _mm512_subs_epu8(a, b); }  // bytewise, saturating at 0
  // Byte c (0..3) of each 32-bit lane, zero-extended, by one byte shuffle (the table's 0x80
  // bytes give zeros; adding c as a 32-bit value moves only each lane's low index).
  static I lane_byte(I v, int c) {
    const __m512i first = _mm512_set1_epi32(int32_t(0x80808000u));
    const __m512i within = _mm512_set4_epi32(12, 8, 4, 0);
    return _mm512_shuffle_epi8(
        v, _mm512_add_epi32(_mm512_add_epi32(first, within), _mm512_set1_epi32(c)));
  }
  static M eqi(I a, I b) { return _mm512_cmpeq_epi32_mask(a, b); }
  static M lti(I a, I b) { return _mm512_cmplt_epi32_mask(a, b); }
  static I mask_bits(M m) { return _mm512_movm_epi32(m); }  // -1 where set
  static F to_float(I a) { return _mm512_cvtepi32_ps(a); }
  static I trunc(F a) { return _mm512_cvttps_epi32(a); }
  static F floor(F a) { return _mm512_roundscale_ps(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }
  static I round_to_int(F a) { return _mm512_cvtps_epi32(a); }  // the current mode, nearest-even
  static I madd16(I a, I b) { return _mm512_madd_epi16(a, b); }
  static F sqrt(F a) { return _mm512_sqrt_ps(a); }
  // a - floor(a) (exact): one vreduceps.
  static F fraction(F a) { return _mm512_reduce_ps(a, _MM_FROUND_TO_NEG_INF); }
  static F abs(F a) {
    return _mm512_castsi512_ps(
        _mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7fffffff)));
  }
  static F lane_offsets() {
    return _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  }

  // An eight-entry table indexed by the low three bits: the table twice, one permute.
  // A 16-entry table indexed by the low four bits.
  static F lookup16(const float* table, I index) {
    return _mm512_permutexvar_ps(index, _mm512_loadu_ps(table));
  }
  static F lookup8(const float* table, I index) {
    return _mm512_permutexvar_ps(index, _mm512_broadcast_f32x8(_mm256_loadu_ps(table)));
  }
  static I gather_i(const int32_t* base, I index) { return _mm512_i32gather_epi32(index, base, 4); }
  static F gather_f(const float* base, I index) { return _mm512_i32gather_ps(index, base, 4); }

  // 16 interleaved RGB pixels (48 floats) to three planes: each plane takes lanes from the
  // first two loads with one two-source permute, and the rest from the third with another.
  static void load_rgb(const float* p, F& r, F& g, F& b) {
    const F v0 = _mm512_loadu_ps(p), v1 = _mm512_loadu_ps(p + 16), v2 = _mm512_loadu_ps(p + 32);
    r = plane<0>(v0, v1, v2);
    g = plane<1>(v0, v1, v2);
    b = plane<2>(v0, v1, v2);
  }
  // The same three planes where the lanes may hold the pixels in another order (the key's sum;
  // the tone map, which restores the order of its packed words with to_pixel_order):
  // lane i of the three vectors holds channel i % 3, (i + 1) % 3 and (i + 2) % 3, so one
  // plane of each channel is two blends; two one-source permutes then bring g and b into r's
  // pixel order. Lane i holds pixel avx512_unordered_pixel(0, i).
  static void load_rgb_unordered(const float* p, F& r, F& g, F& b) {
    F v0 = _mm512_loadu_ps(p), v1 = _mm512_loadu_ps(p + 16), v2 = _mm512_loadu_ps(p + 32);
    // Keep each load one full load: GCC otherwise folds them into masked loads of the same
    // bytes, three times each, which run several times slower here.
    asm("" : "+v"(v0), "+v"(v1), "+v"(v2));
    constexpr M lanes0 = 0x9249, lanes1 = 0x2492, lanes2 = 0x4924;  // lanes i with i % 3 = 0, 1, 2
    r = _mm512_mask_blend_ps(lanes1, _mm512_mask_blend_ps(lanes2, v0, v1), v2);
    const F g_own = _mm512_mask_blend_ps(lanes2, _mm512_mask_blend_ps(lanes0, v0, v1), v2);
    const F b_own = _mm512_mask_blend_ps(lanes0, _mm512_mask_blend_ps(lanes1, v0, v1), v2);
    alignas(64) static constexpr auto g_index = avx512_unordered_index(1);
    alignas(64) static constexpr auto b_index = avx512_unordered_index(2);
    g = _mm512_permutexvar_ps(_mm512_load_si512(g_index.data()), g_own);
    b = _mm512_permutexvar_ps(_mm512_load_si512(b_index.data()), b_own);
  }
  // Per-pixel words computed from load_rgb_unordered's planes, back in pixel order.
  static I to_pixel_order(I words) {
    alignas(64) static constexpr auto index = avx512_pixel_order_index();
    return _mm512_permutexvar_epi32(_mm512_load_si512(index.data()), words);
  }
  static void store_rgb(float* p, F r, F g, F b) {
    _mm512_storeu_ps(p, interleaved<0>(r, g, b));
    _mm512_storeu_ps(p + 16, interleaved<1>(r, g, b));
    _mm512_storeu_ps(p + 32, interleaved<2>(r, g, b));
  }
  // Every step-th pixel: scalar loads into each half, as the AVX2 lanes do (a 16-lane
  // gather is several times slower here).
  static void load_rgb_strided(const float* p, int step, F& r, F& g, F& b) {
    __m256 r0, g0, b0, r1, g1, b1;
    Avx2Lanes::load_rgb_strided(p, step, r0, g0, b0);
    Avx2Lanes::load_rgb_strided(p + 24 * size_t(step), step, r1, g1, b1);
    r = _mm512_insertf32x8(_mm512_castps256_ps512(r0), r1, 1);
    g = _mm512_insertf32x8(_mm512_castps256_ps512(g0), g1, 1);
    b = _mm512_insertf32x8(_mm512_castps256_ps512(b0), b1, 1);
  }
  static I load_rgbe(const uint8_t* p) { return _mm512_loadu_si512(p); }
  // Pixels 0, 2, .., 30 of the next 32, in some lane order (for sums): one in-lane shuffle.
  static I load_rgbe_even(const uint8_t* p) {
    const __m512 a = _mm512_castsi512_ps(load_rgbe(p)), b = _mm512_castsi512_ps(load_rgbe(p + 64));
    return _mm512_castps_si512(_mm512_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
  }
  static I load_rgbe_strided(const uint8_t* p, int step) {
    alignas(64) uint32_t w[16];
    for (int k = 0; k < 16; ++k) __builtin_memcpy(&w[k], p + 4 * size_t(k) * size_t(step), 4);
    return _mm512_load_si512(w);
  }
  // libjpeg's 2x2 means of 32 pixels' packed Cb and Cr column sums (tonemap/body.h: Cb in
  // the low 16 bits, Cr in the high), lane order as avx512_block_index says: 16 bytes of U and
  // 16 of V, (a + b + 1 + (c & 1)) >> 2 for each block c. Every sum of four is at most 1020,
  // so the halves never carry into each other.
  template <bool Unordered>
  static void store_chroma_blocks(uint8_t* u, uint8_t* v, I a, I b) {
    alignas(64) static constexpr auto even = avx512_block_index(Unordered, 0);
    alignas(64) static constexpr auto odd = avx512_block_index(Unordered, 1);
    const I blocks =
        _mm512_add_epi32(_mm512_permutex2var_epi32(a, _mm512_load_si512(even.data()), b),
                         _mm512_permutex2var_epi32(a, _mm512_load_si512(odd.data()), b));
    const I bias = _mm512_set_epi64(0x0002000200010001, 0x0002000200010001, 0x0002000200010001,
                                    0x0002000200010001, 0x0002000200010001, 0x0002000200010001,
                                    0x0002000200010001, 0x0002000200010001);
    const I means = _mm512_srli_epi16(_mm512_add_epi32(blocks, bias), 2);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(u), _mm512_cvtepi32_epi8(means));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v),
                     _mm512_cvtepi32_epi8(_mm512_srli_epi32(means, 16)));
  }
  static void store_i(int32_t* dst, I v) { _mm512_storeu_si512(dst, v); }
  static void store_f(float* dst, F v) { _mm512_storeu_ps(dst, v); }
  static F load_f(const float* src) { return _mm512_loadu_ps(src); }
  static I load_i(const int32_t* src) { return _mm512_loadu_si512(src); }
  static void store_u32(uint8_t* dst, I v) { _mm512_storeu_si512(dst, v); }
  static void store_u8(uint8_t* dst, I v) {  // values 0..255: vpmovdb keeps the low bytes
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), _mm512_cvtepi32_epi8(v));
  }

 private:
  // Plane c (0 r, 1 g, 2 b) of 16 pixels: element 3k + c for lane k, k = 0 .. 15.
  template <int C>
  static F plane(F v0, F v1, F v2) {
    alignas(64) static constexpr int32_t first[16] = {C,
                                                      C + 3,
                                                      C + 6,
                                                      C + 9,
                                                      C + 12,
                                                      C + 15,
                                                      C + 18,
                                                      C + 21,
                                                      C + 24,
                                                      C + 27,
                                                      C + 30 < 32 ? C + 30 : 0,
                                                      C + 33 < 32 ? C + 33 : 0,
                                                      0,
                                                      0,
                                                      0,
                                                      0};
    // Lanes whose element lies in the third load take it from there (16 + element - 32).
    alignas(64) static constexpr int32_t second[16] = {0,
                                                       1,
                                                       2,
                                                       3,
                                                       4,
                                                       5,
                                                       6,
                                                       7,
                                                       8,
                                                       9,
                                                       C + 30 < 32 ? 10 : 16 + C + 30 - 32,
                                                       C + 33 < 32 ? 11 : 16 + C + 33 - 32,
                                                       16 + C + 36 - 32,
                                                       16 + C + 39 - 32,
                                                       16 + C + 42 - 32,
                                                       16 + C + 45 - 32};
    const F ab = _mm512_permutex2var_ps(v0, _mm512_load_si512(first), v1);
    return _mm512_permutex2var_ps(ab, _mm512_load_si512(second), v2);
  }
  // Output vector j (floats 16j .. 16j + 15) of the interleaved pixels: float n is channel
  // n % 3 of pixel n / 3. Taken from r and g first, then b.
  template <int J>
  static F interleaved(F r, F g, F b) {
    // r is source 0 (index = pixel), g source 1 (16 + pixel); b lanes marked and filled next.
    alignas(64) static constexpr int32_t rg[16] = {
#define HDRCAST_RG(k)                                    \
  (((16 * J + (k)) % 3) == 0   ? (16 * J + (k)) / 3      \
   : ((16 * J + (k)) % 3) == 1 ? 16 + (16 * J + (k)) / 3 \
                               : 0)
        HDRCAST_RG(0),  HDRCAST_RG(1),  HDRCAST_RG(2),  HDRCAST_RG(3),
        HDRCAST_RG(4),  HDRCAST_RG(5),  HDRCAST_RG(6),  HDRCAST_RG(7),
        HDRCAST_RG(8),  HDRCAST_RG(9),  HDRCAST_RG(10), HDRCAST_RG(11),
        HDRCAST_RG(12), HDRCAST_RG(13), HDRCAST_RG(14), HDRCAST_RG(15)};
#undef HDRCAST_RG
    alignas(64) static constexpr int32_t withb[16] = {
#define HDRCAST_B(k) (((16 * J + (k)) % 3) == 2 ? 16 + (16 * J + (k)) / 3 : (k))
        HDRCAST_B(0),  HDRCAST_B(1),  HDRCAST_B(2),  HDRCAST_B(3), HDRCAST_B(4),  HDRCAST_B(5),
        HDRCAST_B(6),  HDRCAST_B(7),  HDRCAST_B(8),  HDRCAST_B(9), HDRCAST_B(10), HDRCAST_B(11),
        HDRCAST_B(12), HDRCAST_B(13), HDRCAST_B(14), HDRCAST_B(15)};
#undef HDRCAST_B
    const F t = _mm512_permutex2var_ps(r, _mm512_load_si512(rg), g);
    return _mm512_permutex2var_ps(t, _mm512_load_si512(withb), b);
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
