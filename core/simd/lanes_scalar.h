// One-lane "vectors": the scalar instance of every lane-templated kernel, and so its
// specification. Each operation is the one the SIMD lanes perform (min and max keep minps /
// maxps semantics: the second operand when either is NaN). For kernel files only.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "simd/isa_namespace.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

struct ScalarLanes {
  static constexpr int width = 1;
  static constexpr bool reference = false;
  static constexpr bool permute16 = false;  // a 16-entry table is not one instruction
  using F = float;
  using I = int32_t;
  using M = bool;

  static F set(float v) { return v; }
  static I seti(int32_t v) { return v; }
  static F add(F a, F b) { return a + b; }
  static F sub(F a, F b) { return a - b; }
  static F mul(F a, F b) { return a * b; }
  static F div(F a, F b) { return a / b; }
  static F min(F a, F b) { return a < b ? a : b; }
  static F max(F a, F b) { return a > b ? a : b; }
  static M lt(F a, F b) { return a < b; }
  static M le(F a, F b) { return a <= b; }
  static M gt(F a, F b) { return a > b; }
  static M and_m(M a, M b) { return a && b; }
  static M or_m(M a, M b) { return a || b; }
  static int movemask(M m) { return m ? 1 : 0; }
  static bool any(M m) { return m; }
  static F select(M m, F a, F b) { return m ? a : b; }
  static I bits(F a) {
    I i;
    std::memcpy(&i, &a, 4);
    return i;
  }
  static F from_bits(I i) {
    F f;
    std::memcpy(&f, &i, 4);
    return f;
  }
  static I srl(I a, int n) { return I(uint32_t(a) >> n); }
  static I sra(I a, int n) { return a >> n; }  // arithmetic, as psrad (C++20; GCC always)
  static I sll(I a, int n) { return I(uint32_t(a) << n); }
  static I andi(I a, I b) { return a & b; }
  static I ori(I a, I b) { return a | b; }
  static I addi(I a, I b) { return I(uint32_t(a) + uint32_t(b)); }
  static I subi(I a, I b) { return I(uint32_t(a) - uint32_t(b)); }
  static M eqi(I a, I b) { return a == b; }
  static M lti(I a, I b) { return a < b; }
  static F to_float(I a) { return float(a); }
  static I trunc(F a) { return I(a); }  // cvttps: toward zero (inputs here are in range)
  static F lookup(const float* table, I index) { return table[index]; }
  static F lookup8(const float* table, I index) { return table[index & 7]; }  // as vpermps
  // m in [1, 2) of positive normal x = m 2^e (any finite value for other x).
  static F mantissa(F x) { return from_bits((bits(x) & 0x007fffff) | 0x3f800000); }

  static void load_rgb(const float* p, F& r, F& g, F& b) {
    r = p[0];
    g = p[1];
    b = p[2];
  }
  static I load_rgbe(const uint8_t* p) {
    uint32_t w;
    std::memcpy(&w, p, 4);
    return I(w);
  }
  static void store_i(int32_t* dst, I v) { *dst = v; }
  static void store_f(float* dst, F v) { *dst = v; }
  static F load_f(const float* src) { return *src; }
  static I load_i(const int32_t* src) { return *src; }
  static void store_u32(uint8_t* dst, I v) { std::memcpy(dst, &v, 4); }
  static void store_u8(uint8_t* dst, I v) { *dst = uint8_t(v); }
  static I mask_bits(M m) { return m ? -1 : 0; }
  static I maxi(I a, I b) { return a > b ? a : b; }
  static void load_rgb_strided(const float* p, int, F& r, F& g, F& b) { load_rgb(p, r, g, b); }
  static I load_rgbe_strided(const uint8_t* p, int) { return load_rgbe(p); }
  // For the shading layer (shading.h).
  static F sqrt(F a) { return std::sqrt(a); }  // correctly rounded, as sqrtps
  static F abs(F a) { return from_bits(bits(a) & 0x7fffffff); }
  static M ge(F a, F b) { return a >= b; }
  static M andnot_m(M a, M b) { return !a && b; }
  static I select_i(M m, I a, I b) { return m ? a : b; }
  static F lane_offsets() { return 0.0f; }
  static I round_to_int(F a) {
    return I(std::lrint(a));
  }  // cvtps2dq: the current mode, nearest-even
  static I xori(I a, I b) { return a ^ b; }
  // pmaddwd: the two signed 16-bit halves of a times those of b, summed.
  static I madd16(I a, I b) {
    return I(uint32_t(int32_t(int16_t(a & 0xffff)) * int32_t(int16_t(b & 0xffff)) +
                      int32_t(int16_t(uint32_t(a) >> 16)) * int32_t(int16_t(uint32_t(b) >> 16))));
  }
  static I gather_i(const int32_t* base, I index) { return base[index]; }
  static F gather_f(const float* base, I index) { return base[index]; }
  static void store_rgb(float* p, F r, F g, F b) {
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
