// Four-lane SSE2 vectors for the lane-templated kernels. For SSE2 kernel files only.
#pragma once

#include <emmintrin.h>

#include <cstdint>

#include "simd/isa_namespace.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

struct Sse2Lanes {
  static constexpr int width = 4;
  static constexpr bool reference = false;
  static constexpr bool permute16 = false;        // a 16-entry table is not one instruction
  static constexpr bool gathers_by_loads = true;  // no gather instruction: one load a lane
  using F = __m128;
  using I = __m128i;
  using M = __m128;

  static F set(float v) { return _mm_set1_ps(v); }
  static I seti(int32_t v) { return _mm_set1_epi32(v); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F div(F a, F b) { return _mm_div_ps(a, b); }
  static F min(F a, F b) { return _mm_min_ps(a, b); }
  static F max(F a, F b) { return _mm_max_ps(a, b); }
  static M lt(F a, F b) { return _mm_cmplt_ps(a, b); }
  static M le(F a, F b) { return _mm_cmple_ps(a, b); }
  static M gt(F a, F b) { return _mm_cmpgt_ps(a, b); }
  static M and_m(M a, M b) { return _mm_and_ps(a, b); }
  static M or_m(M a, M b) { return _mm_or_ps(a, b); }
  static int movemask(M m) { return _mm_movemask_ps(m); }
  static bool any(M m) { return _mm_movemask_ps(m) != 0; }
  static F select(M m, F a, F b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
  static I bits(F a) { return _mm_castps_si128(a); }
  static F from_bits(I i) { return _mm_castsi128_ps(i); }
  static I srl(I a, int n) { return _mm_srli_epi32(a, n); }
  static I sra(I a, int n) { return _mm_srai_epi32(a, n); }
  // m in [1, 2) of positive normal x = m 2^e (any finite value for other x).
  static F mantissa(F x) {
    return _mm_or_ps(_mm_and_ps(x, _mm_castsi128_ps(_mm_set1_epi32(0x007fffff))),
                     _mm_castsi128_ps(_mm_set1_epi32(0x3f800000)));
  }
  static I sll(I a, int n) { return _mm_slli_epi32(a, n); }
  static I andi(I a, I b) { return _mm_and_si128(a, b); }
  static I ori(I a, I b) { return _mm_or_si128(a, b); }
  static I addi(I a, I b) { return _mm_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm_sub_epi32(a, b); }
  static M eqi(I a, I b) { return _mm_castsi128_ps(_mm_cmpeq_epi32(a, b)); }
  static M lti(I a, I b) { return _mm_castsi128_ps(_mm_cmplt_epi32(a, b)); }
  static F to_float(I a) { return _mm_cvtepi32_ps(a); }
  static I trunc(F a) { return _mm_cvttps_epi32(a); }
  static F lookup(const float* table, I index) {
    alignas(16) int32_t k[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(k), index);
    return _mm_setr_ps(table[k[0]], table[k[1]], table[k[2]], table[k[3]]);
  }
  static F lookup8(const float* table, I index) {
    return lookup(table, _mm_and_si128(index, _mm_set1_epi32(7)));
  }

  static void load_rgb(const float* p, F& r, F& g, F& b) {
    const __m128 v0 = _mm_loadu_ps(p), v1 = _mm_loadu_ps(p + 4), v2 = _mm_loadu_ps(p + 8);
    const __m128 t0 = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 0, 3, 0));  // r0 r1 g1 b1
    const __m128 t1 = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(1, 0, 3, 2));  // r2 g2 b2 r3
    r = _mm_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 0, 1, 0));
    const __m128 t2 = _mm_shuffle_ps(v0, t0, _MM_SHUFFLE(3, 2, 2, 1));  // g0 b0 g1 b1
    const __m128 t3 = _mm_shuffle_ps(t1, v2, _MM_SHUFFLE(3, 2, 2, 1));  // g2 b2 g3 b3
    g = _mm_shuffle_ps(t2, t3, _MM_SHUFFLE(2, 0, 2, 0));
    b = _mm_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 1, 3, 1));
  }
  static I load_rgbe(const uint8_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  }
  static void store_i(int32_t* dst, I v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), v); }
  static void store_f(float* dst, F v) { _mm_storeu_ps(dst, v); }
  static F load_f(const float* src) { return _mm_loadu_ps(src); }
  static I load_i(const int32_t* src) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
  }
  static void store_u32(uint8_t* dst, I v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), v); }
  static void store_u8(uint8_t* dst, I v) {  // values 0..255
    const __m128i w = _mm_packs_epi32(v, v);
    const int32_t four = _mm_cvtsi128_si32(_mm_packus_epi16(w, w));
    __builtin_memcpy(dst, &four, 4);
  }
  static I mask_bits(M m) { return _mm_castps_si128(m); }
  static I maxi(I a, I b) {
    const __m128i gt = _mm_cmpgt_epi32(a, b);
    return _mm_or_si128(_mm_and_si128(gt, a), _mm_andnot_si128(gt, b));
  }
  static void load_rgb_strided(const float* p, int step, F& r, F& g, F& b) {
    const size_t s = 3 * size_t(step);
    r = _mm_setr_ps(p[0], p[s], p[2 * s], p[3 * s]);
    g = _mm_setr_ps(p[1], p[s + 1], p[2 * s + 1], p[3 * s + 1]);
    b = _mm_setr_ps(p[2], p[s + 2], p[2 * s + 2], p[3 * s + 2]);
  }
  // Pixels 0, 2, 4, 6 of the next eight, in some lane order (for sums).
  static I load_rgbe_even(const uint8_t* p) {
    const __m128 a = _mm_castsi128_ps(load_rgbe(p)), b = _mm_castsi128_ps(load_rgbe(p + 16));
    return _mm_castps_si128(_mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
  }
  static I load_rgbe_strided(const uint8_t* p, int step) {
    alignas(16) uint32_t w[4];
    for (int k = 0; k < 4; ++k) __builtin_memcpy(&w[k], p + 4 * size_t(k) * size_t(step), 4);
    return _mm_load_si128(reinterpret_cast<const __m128i*>(w));
  }
  // For the shading layer (shading.h).
  static F sqrt(F a) { return _mm_sqrt_ps(a); }
  static F abs(F a) { return _mm_and_ps(a, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))); }
  static M ge(F a, F b) { return _mm_cmpge_ps(a, b); }
  static M andnot_m(M a, M b) { return _mm_andnot_ps(a, b); }
  static I select_i(M m, I a, I b) {
    const __m128i k = _mm_castps_si128(m);
    return _mm_or_si128(_mm_and_si128(k, a), _mm_andnot_si128(k, b));
  }
  static F lane_offsets() { return _mm_setr_ps(0, 1, 2, 3); }
  static I round_to_int(F a) { return _mm_cvtps_epi32(a); }
  static I xori(I a, I b) { return _mm_xor_si128(a, b); }
  static I madd16(I a, I b) { return _mm_madd_epi16(a, b); }
  static I gather_i(const int32_t* base, I index) {  // SSE2 has no gather
    alignas(16) int32_t k[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(k), index);
    return _mm_setr_epi32(base[k[0]], base[k[1]], base[k[2]], base[k[3]]);
  }
  static F gather_f(const float* base, I index) { return lookup(base, index); }
  // Bytes, 4 * width to a vector (the RGBE decoder's runs, literals and planes).
  static I load_bytes(const uint8_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  }
  static void store_bytes(uint8_t* p, I v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
  static void stream_bytes(uint8_t* p, I v) {  // p 16-byte aligned; the caller fences
    _mm_stream_si128(reinterpret_cast<__m128i*>(p), v);
  }
  static I splat_byte(uint8_t v) { return _mm_set1_epi8(char(v)); }
  static I select_bytes(I mask, I a, I b) {  // a where mask's bytes are 0xff, else b
    return _mm_or_si128(_mm_and_si128(mask, a), _mm_andnot_si128(mask, b));
  }
  static uint32_t equal_byte_bits(I a, I b) {  // bit k: byte k of a equals byte k of b
    return uint32_t(_mm_movemask_epi8(_mm_cmpeq_epi8(a, b)));
  }
  // Four planes of 4 * width bytes into 4 * width RGBE pixels, out[k] the k-th quarter.
  static void interleave_bytes(I r, I g, I b, I e, I out[4]) {
    const __m128i rg_lo = _mm_unpacklo_epi8(r, g), rg_hi = _mm_unpackhi_epi8(r, g);
    const __m128i be_lo = _mm_unpacklo_epi8(b, e), be_hi = _mm_unpackhi_epi8(b, e);
    out[0] = _mm_unpacklo_epi16(rg_lo, be_lo);
    out[1] = _mm_unpackhi_epi16(rg_lo, be_lo);
    out[2] = _mm_unpacklo_epi16(rg_hi, be_hi);
    out[3] = _mm_unpackhi_epi16(rg_hi, be_hi);
  }
  static void store_rgb(float* p, F r, F g, F b) {  // seven shuffles for three stores
    const __m128 rg_lo = _mm_unpacklo_ps(r, g);     // r0 g0 r1 g1
    const __m128 rg_hi = _mm_unpackhi_ps(r, g);     // r2 g2 r3 g3
    const __m128 x = _mm_shuffle_ps(b, rg_lo, _MM_SHUFFLE(3, 2, 1, 0));       // b0 b1 r1 g1
    const __m128 y = _mm_shuffle_ps(b, rg_hi, _MM_SHUFFLE(3, 2, 3, 2));       // b2 b3 r3 g3
    _mm_storeu_ps(p + 0, _mm_shuffle_ps(rg_lo, x, _MM_SHUFFLE(2, 0, 1, 0)));  // r0 g0 b0 r1
    _mm_storeu_ps(p + 4, _mm_shuffle_ps(x, rg_hi, _MM_SHUFFLE(1, 0, 1, 3)));  // g1 b1 r2 g2
    _mm_storeu_ps(p + 8, _mm_shuffle_ps(y, y, _MM_SHUFFLE(1, 3, 2, 0)));      // b2 r3 g3 b3
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
