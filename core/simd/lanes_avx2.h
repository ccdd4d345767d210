// Eight-lane AVX2 vectors for the lane-templated kernels. For AVX2 kernel files only.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "simd/isa_namespace.h"
#include "simd/lanes_sse2.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

struct Avx2Lanes {
  static constexpr int width = 8;
  static constexpr bool reference = false;
  static constexpr bool permute16 = false;  // a 16-entry table is not one instruction
  using F = __m256;
  using I = __m256i;
  using M = __m256;

  static F set(float v) { return _mm256_set1_ps(v); }
  static I seti(int32_t v) { return _mm256_set1_epi32(v); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  // Rounded once: only for steps whose results do not depend on the rounding (see Avx512Lanes).
  static F fused_mul_add(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static M lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static M le(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M and_m(M a, M b) { return _mm256_and_ps(a, b); }
  static M or_m(M a, M b) { return _mm256_or_ps(a, b); }
  static int movemask(M m) { return _mm256_movemask_ps(m); }
  static bool any(M m) { return _mm256_movemask_ps(m) != 0; }
  static F select(M m, F a, F b) { return _mm256_blendv_ps(b, a, m); }
  static I bits(F a) { return _mm256_castps_si256(a); }
  static F from_bits(I i) { return _mm256_castsi256_ps(i); }
  static I srl(I a, int n) { return _mm256_srli_epi32(a, n); }
  static I sra(I a, int n) { return _mm256_srai_epi32(a, n); }
  // m in [1, 2) of positive normal x = m 2^e (any finite value for other x).
  static F mantissa(F x) {
    return _mm256_or_ps(_mm256_and_ps(x, _mm256_castsi256_ps(_mm256_set1_epi32(0x007fffff))),
                        _mm256_castsi256_ps(_mm256_set1_epi32(0x3f800000)));
  }
  static I sll(I a, int n) { return _mm256_slli_epi32(a, n); }
  static I andi(I a, I b) { return _mm256_and_si256(a, b); }
  static I ori(I a, I b) { return _mm256_or_si256(a, b); }
  static I addi(I a, I b) { return _mm256_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm256_sub_epi32(a, b); }
  static M eqi(I a, I b) { return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)); }
  static M lti(I a, I b) { return _mm256_castsi256_ps(_mm256_cmpgt_epi32(b, a)); }
  static F to_float(I a) { return _mm256_cvtepi32_ps(a); }
  static I trunc(F a) { return _mm256_cvttps_epi32(a); }
  static F floor(F a) { return _mm256_round_ps(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }
  // A table of at most 16 entries: two in-register permutes and a blend (a gather is slower).
  static F lookup(const float* table, I index) {
    const F lo = _mm256_permutevar8x32_ps(_mm256_loadu_ps(table), index);
    const F hi = _mm256_permutevar8x32_ps(_mm256_loadu_ps(table + 8), index);
    return _mm256_blendv_ps(lo, hi,
                            _mm256_castsi256_ps(_mm256_cmpgt_epi32(index, _mm256_set1_epi32(7))));
  }

  // An eight-entry table indexed by the low three bits: one permute.
  static F lookup8(const float* table, I index) {
    return _mm256_permutevar8x32_ps(_mm256_loadu_ps(table), index);
  }

  static void load_rgb(const float* p, F& r, F& g, F& b) {
    const __m256 v0 =
        _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 12), 1);
    const __m256 v1 =
        _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 16), 1);
    const __m256 v2 =
        _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 20), 1);
    const __m256 t0 = _mm256_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 0, 3, 0));
    const __m256 t1 = _mm256_shuffle_ps(v1, v2, _MM_SHUFFLE(1, 0, 3, 2));
    r = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 0, 1, 0));
    const __m256 t2 = _mm256_shuffle_ps(v0, t0, _MM_SHUFFLE(3, 2, 2, 1));
    const __m256 t3 = _mm256_shuffle_ps(t1, v2, _MM_SHUFFLE(3, 2, 2, 1));
    g = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(2, 0, 2, 0));
    b = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 1, 3, 1));
  }
  static I load_rgbe(const uint8_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  static void store_i(int32_t* dst, I v) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), v);
  }
  static void store_f(float* dst, F v) { _mm256_storeu_ps(dst, v); }
  static F load_f(const float* src) { return _mm256_loadu_ps(src); }
  static I load_i(const int32_t* src) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src));
  }
  static void store_u32(uint8_t* dst, I v) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), v);
  }
  static void store_u8(uint8_t* dst, I v) {  // values 0..255
    const __m128i lo = _mm256_castsi256_si128(v), hi = _mm256_extracti128_si256(v, 1);
    const __m128i w = _mm_packs_epi32(lo, hi);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), _mm_packus_epi16(w, w));
  }
  // Two and four vectors of values 0..255 as 16 and 32 bytes: the packs work within 128-bit
  // halves, so one permute puts the groups of four back in order.
  static void store_u8_pair(uint8_t* dst, I a, I b) {
    const __m256i w = _mm256_permute4x64_epi64(_mm256_packs_epi32(a, b), 0xd8);  // a0-7 b0-7
    const __m256i bytes = _mm256_packus_epi16(w, w);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), _mm256_castsi256_si128(bytes));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + 8), _mm256_extracti128_si256(bytes, 1));
  }
  static void store_u8_quad(uint8_t* dst, I a, I b, I c, I d) {
    const __m256i bytes = _mm256_packus_epi16(_mm256_packs_epi32(a, b), _mm256_packs_epi32(c, d));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(dst),
        _mm256_permutevar8x32_epi32(bytes, _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7)));
  }
  // libjpeg's 2x2 means of 16 pixels' packed Cb and Cr column sums (tonemap/body.h: Cb in the
  // low 16 bits, Cr in the high), in pixel order: 8 bytes of U and 8 of V, (a + b + 1 + (c & 1))
  // >> 2 for each block c. Every sum of four is at most 1020, so the halves never carry into
  // each other. The rows come in pixel order on these lanes, so `Unordered` is never asked for.
  template <bool Unordered>
  static void store_chroma_blocks(uint8_t* u, uint8_t* v, I a, I b) {
    static_assert(!Unordered);
    // hadd: a0+a1, a2+a3, b0+b1, b2+b3 | a4+a5, a6+a7, b4+b5, b6+b7; the permute puts a's
    // four blocks before b's.
    const I blocks = _mm256_permute4x64_epi64(_mm256_hadd_epi32(a, b), _MM_SHUFFLE(3, 1, 2, 0));
    const I means =
        _mm256_srli_epi16(_mm256_add_epi32(blocks, _mm256_set1_epi64x(0x0002000200010001)), 2);
    // Each half's four U bytes (byte 0 of a lane), then its four V bytes (byte 2).
    const I picked = _mm256_shuffle_epi8(
        means, _mm256_setr_epi8(0, 4, 8, 12, 2, 6, 10, 14, -1, -1, -1, -1, -1, -1, -1, -1, 0, 4, 8,
                                12, 2, 6, 10, 14, -1, -1, -1, -1, -1, -1, -1, -1));
    const __m128i uv = _mm256_castsi256_si128(
        _mm256_permutevar8x32_epi32(picked, _mm256_setr_epi32(0, 4, 1, 5, 2, 3, 6, 7)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(u), uv);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(v), _mm_unpackhi_epi64(uv, uv));
  }
  static I mask_bits(M m) { return _mm256_castps_si256(m); }
  static I maxi(I a, I b) { return _mm256_max_epi32(a, b); }
  static I subs_u8(I a, I b) { return _mm256_subs_epu8(a, b); }  // bytewise, saturating at 0
  static void load_rgb_strided(const float* p, int step, F& r, F& g, F& b) {
    const size_t s = 3 * size_t(step);
    r = _mm256_setr_ps(p[0], p[s], p[2 * s], p[3 * s], p[4 * s], p[5 * s], p[6 * s], p[7 * s]);
    g = _mm256_setr_ps(p[1], p[s + 1], p[2 * s + 1], p[3 * s + 1], p[4 * s + 1], p[5 * s + 1],
                       p[6 * s + 1], p[7 * s + 1]);
    b = _mm256_setr_ps(p[2], p[s + 2], p[2 * s + 2], p[3 * s + 2], p[4 * s + 2], p[5 * s + 2],
                       p[6 * s + 2], p[7 * s + 2]);
  }
  // Pixels 0, 2, .., 14 of the next 16, in some lane order (for sums): one in-lane shuffle.
  static I load_rgbe_even(const uint8_t* p) {
    const __m256 a = _mm256_castsi256_ps(load_rgbe(p)), b = _mm256_castsi256_ps(load_rgbe(p + 32));
    return _mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
  }
  static I load_rgbe_strided(const uint8_t* p, int step) {
    alignas(32) uint32_t w[8];
    for (int k = 0; k < 8; ++k) __builtin_memcpy(&w[k], p + 4 * size_t(k) * size_t(step), 4);
    return _mm256_load_si256(reinterpret_cast<const __m256i*>(w));
  }
  // For the shading layer (shading.h).
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F abs(F a) { return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))); }
  static M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static M andnot_m(M a, M b) { return _mm256_andnot_ps(a, b); }
  static I select_i(M m, I a, I b) { return _mm256_blendv_epi8(b, a, _mm256_castps_si256(m)); }
  static F lane_offsets() { return _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7); }
  static I round_to_int(F a) { return _mm256_cvtps_epi32(a); }
  static I xori(I a, I b) { return _mm256_xor_si256(a, b); }
  static I madd16(I a, I b) { return _mm256_madd_epi16(a, b); }
  static I gather_i(const int32_t* base, I index) { return _mm256_i32gather_epi32(base, index, 4); }
  static F gather_f(const float* base, I index) { return _mm256_i32gather_ps(base, index, 4); }
  // Bytes, 4 * width to a vector (the RGBE decoder's runs, literals and planes).
  static I load_bytes(const uint8_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  static void store_bytes(uint8_t* p, I v) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
  }
  static void stream_bytes(uint8_t* p, I v) {  // p 32-byte aligned; the caller fences
    _mm256_stream_si256(reinterpret_cast<__m256i*>(p), v);
  }
  static I splat_byte(uint8_t v) { return _mm256_set1_epi8(char(v)); }
  static I select_bytes(I mask, I a, I b) { return _mm256_blendv_epi8(b, a, mask); }
  static uint32_t equal_byte_bits(I a, I b) {
    return uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(a, b)));
  }
  // SSE2's unpacks work within each 128-bit half; the permutes put the halves in pixel order.
  static void interleave_bytes(I r, I g, I b, I e, I out[4]) {
    const __m256i rg_lo = _mm256_unpacklo_epi8(r, g);  // pixels 0-7 | 16-23
    const __m256i rg_hi = _mm256_unpackhi_epi8(r, g);  // pixels 8-15 | 24-31
    const __m256i be_lo = _mm256_unpacklo_epi8(b, e);
    const __m256i be_hi = _mm256_unpackhi_epi8(b, e);
    const __m256i p0 = _mm256_unpacklo_epi16(rg_lo, be_lo);  // 0-3 | 16-19
    const __m256i p1 = _mm256_unpackhi_epi16(rg_lo, be_lo);  // 4-7 | 20-23
    const __m256i p2 = _mm256_unpacklo_epi16(rg_hi, be_hi);  // 8-11 | 24-27
    const __m256i p3 = _mm256_unpackhi_epi16(rg_hi, be_hi);  // 12-15 | 28-31
    out[0] = _mm256_permute2x128_si256(p0, p1, 0x20);
    out[1] = _mm256_permute2x128_si256(p2, p3, 0x20);
    out[2] = _mm256_permute2x128_si256(p0, p1, 0x31);
    out[3] = _mm256_permute2x128_si256(p2, p3, 0x31);
  }
  // Byte c (0..3) of each 32-bit lane, zero-extended, by one byte shuffle (the table's 0x80
  // bytes give zeros; adding c as a 32-bit value moves only each lane's low index).
  static I lane_byte(I v, int c) {
    const __m256i first = _mm256_setr_epi8(0, -128, -128, -128, 4, -128, -128, -128, 8, -128, -128,
                                           -128, 12, -128, -128, -128, 0, -128, -128, -128, 4, -128,
                                           -128, -128, 8, -128, -128, -128, 12, -128, -128, -128);
    return _mm256_shuffle_epi8(v, _mm256_add_epi32(first, _mm256_set1_epi32(c)));
  }
  static void store_rgb(float* p, F r, F g, F b) {  // SSE2's shuffles per half, then the halves
    const __m256 rg_lo = _mm256_unpacklo_ps(r, g);
    const __m256 rg_hi = _mm256_unpackhi_ps(r, g);
    const __m256 x = _mm256_shuffle_ps(b, rg_lo, _MM_SHUFFLE(3, 2, 1, 0));
    const __m256 y = _mm256_shuffle_ps(b, rg_hi, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 v0 = _mm256_shuffle_ps(rg_lo, x, _MM_SHUFFLE(2, 0, 1, 0));
    const __m256 v1 = _mm256_shuffle_ps(x, rg_hi, _MM_SHUFFLE(1, 0, 1, 3));
    const __m256 v2 = _mm256_shuffle_ps(y, y, _MM_SHUFFLE(1, 3, 2, 0));
    _mm256_storeu_ps(p + 0, _mm256_permute2f128_ps(v0, v1, 0x20));
    _mm256_storeu_ps(p + 8, _mm256_permute2f128_ps(v2, v0, 0x30));
    _mm256_storeu_ps(p + 16, _mm256_permute2f128_ps(v1, v2, 0x31));
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
