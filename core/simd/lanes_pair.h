// Two vectors of a lane type side by side as one lane type of twice the width. A long
// dependent chain (the shader's: normalise, intersect, reflect, address, gather, decode) then
// runs as two independent chains in one loop body, so the core overlaps their latencies.
// Every operation applies to each half, so results equal V's, lane for lane. ChainLanes nests
// pairs for four (or more) chains.
#pragma once

#include <cstdint>

#include "simd/isa_namespace.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

template <class V>
struct PairLanes {
  using Half = V;  // for steps that act on each vector alone (a rare branch, say)
  static constexpr int width = 2 * V::width;
  static constexpr bool reference = false;
  static constexpr bool permute16 = V::permute16;
  struct F {
    typename V::F a, b;
  };
  struct I {
    typename V::I a, b;
  };
  struct M {
    typename V::M a, b;
  };

  static F set(float v) { return {V::set(v), V::set(v)}; }
  static I seti(int32_t v) { return {V::seti(v), V::seti(v)}; }
#define HDRCAST_PAIR_F2(name)                      \
  static F name(F x, F y) {                        \
    return {V::name(x.a, y.a), V::name(x.b, y.b)}; \
  }
#define HDRCAST_PAIR_I2(name)                      \
  static I name(I x, I y) {                        \
    return {V::name(x.a, y.a), V::name(x.b, y.b)}; \
  }
#define HDRCAST_PAIR_M2(name)                      \
  static M name(M x, M y) {                        \
    return {V::name(x.a, y.a), V::name(x.b, y.b)}; \
  }
#define HDRCAST_PAIR_CMP(name)                     \
  static M name(F x, F y) {                        \
    return {V::name(x.a, y.a), V::name(x.b, y.b)}; \
  }
  HDRCAST_PAIR_F2(add)
  HDRCAST_PAIR_F2(sub)
  HDRCAST_PAIR_F2(mul)
  HDRCAST_PAIR_F2(div)
  HDRCAST_PAIR_F2(min)
  HDRCAST_PAIR_F2(max)
  HDRCAST_PAIR_I2(andi)
  HDRCAST_PAIR_I2(ori)
  HDRCAST_PAIR_I2(xori)
  HDRCAST_PAIR_I2(addi)
  HDRCAST_PAIR_I2(subi)
  HDRCAST_PAIR_M2(and_m)
  HDRCAST_PAIR_M2(or_m)
  HDRCAST_PAIR_M2(andnot_m)
  HDRCAST_PAIR_CMP(lt)
  HDRCAST_PAIR_CMP(le)
  HDRCAST_PAIR_CMP(gt)
  HDRCAST_PAIR_CMP(ge)
#undef HDRCAST_PAIR_F2
#undef HDRCAST_PAIR_I2
#undef HDRCAST_PAIR_M2
#undef HDRCAST_PAIR_CMP
  static M lti(I x, I y) {
    return {V::lti(x.a, y.a), V::lti(x.b, y.b)};
  }
  static F sqrt(F x) {
    return {V::sqrt(x.a), V::sqrt(x.b)};
  }
  static F abs(F x) {
    return {V::abs(x.a), V::abs(x.b)};
  }
  static F fraction(F x) requires requires(typename V::F v) {
    V::fraction(v);
  }
  { return {V::fraction(x.a), V::fraction(x.b)}; }
  static F floor(F x) requires requires(typename V::F v) {
    V::floor(v);
  }
  { return {V::floor(x.a), V::floor(x.b)}; }
  static F fused_mul_add(F x, F y, F z) requires requires(typename V::F v) {
    V::fused_mul_add(v, v, v);
  }
  { return {V::fused_mul_add(x.a, y.a, z.a), V::fused_mul_add(x.b, y.b, z.b)}; }
  static bool any(M m) {
    return V::any(V::or_m(m.a, m.b));
  }
  static F select(M m, F x, F y) {
    return {V::select(m.a, x.a, y.a), V::select(m.b, x.b, y.b)};
  }
  static I select_i(M m, I x, I y) {
    return {V::select_i(m.a, x.a, y.a), V::select_i(m.b, x.b, y.b)};
  }
  static I bits(F x) {
    return {V::bits(x.a), V::bits(x.b)};
  }
  static F from_bits(I x) {
    return {V::from_bits(x.a), V::from_bits(x.b)};
  }
  static I srl(I x, int n) {
    return {V::srl(x.a, n), V::srl(x.b, n)};
  }
  static I sra(I x, int n) {
    return {V::sra(x.a, n), V::sra(x.b, n)};
  }
  static I sll(I x, int n) {
    return {V::sll(x.a, n), V::sll(x.b, n)};
  }
  static I mask_bits(M m) {
    return {V::mask_bits(m.a), V::mask_bits(m.b)};
  }
  static F to_float(I x) {
    return {V::to_float(x.a), V::to_float(x.b)};
  }
  static I trunc(F x) {
    return {V::trunc(x.a), V::trunc(x.b)};
  }
  static I round_to_int(F x) {
    return {V::round_to_int(x.a), V::round_to_int(x.b)};
  }
  static F lane_offsets() {
    return {V::lane_offsets(), V::add(V::lane_offsets(), V::set(float(V::width)))};
  }
  static I gather_i(const int32_t* base, I i) {
    return {V::gather_i(base, i.a), V::gather_i(base, i.b)};
  }
  static F gather_f(const float* base, I i) {
    return {V::gather_f(base, i.a), V::gather_f(base, i.b)};
  }
  static M eqi(I x, I y) {
    return {V::eqi(x.a, y.a), V::eqi(x.b, y.b)};
  }
  static I madd16(I x, I y) {
    return {V::madd16(x.a, y.a), V::madd16(x.b, y.b)};
  }
  static I maxi(I x, I y) {
    return {V::maxi(x.a, y.a), V::maxi(x.b, y.b)};
  }
  static I subs_u8(I x, I y) requires requires(typename V::I v) {
    V::subs_u8(v, v);
  }
  { return {V::subs_u8(x.a, y.a), V::subs_u8(x.b, y.b)}; }
  static I lane_byte(I x, int c) requires requires(typename V::I v) {
    V::lane_byte(v, c);
  }
  { return {V::lane_byte(x.a, c), V::lane_byte(x.b, c)}; }
  static F lookup8(const float* table, I i) {
    return {V::lookup8(table, i.a), V::lookup8(table, i.b)};
  }
  static F lookup16(const float* table, I i) {
    return {V::lookup16(table, i.a), V::lookup16(table, i.b)};
  }
  static F mantissa(F x) {
    return {V::mantissa(x.a), V::mantissa(x.b)};
  }
  static void load_rgb(const float* p, F& r, F& g, F& b) {
    V::load_rgb(p, r.a, g.a, b.a);
    V::load_rgb(p + 3 * V::width, r.b, g.b, b.b);
  }
  // Where V has the unordered split (lanes_avx512.h): each half as V does it.
  static void load_rgb_unordered(const float* p, F& r, F& g, F& b) requires
      requires(typename V::F x) {
    V::load_rgb_unordered(p, x, x, x);
  }
  {
    V::load_rgb_unordered(p, r.a, g.a, b.a);
    V::load_rgb_unordered(p + 3 * V::width, r.b, g.b, b.b);
  }
  static I to_pixel_order(I words) requires requires(typename V::I x) {
    V::to_pixel_order(x);
  }
  { return {V::to_pixel_order(words.a), V::to_pixel_order(words.b)}; }
  static I load_rgbe(const uint8_t* p) {
    return {V::load_rgbe(p), V::load_rgbe(p + 4 * V::width)};
  }
  static I load_i(const int32_t* p) {
    return {V::load_i(p), V::load_i(p + V::width)};
  }
  static F load_f(const float* p) {
    return {V::load_f(p), V::load_f(p + V::width)};
  }
  static void store_i(int32_t* p, I v) {
    V::store_i(p, v.a);
    V::store_i(p + V::width, v.b);
  }
  static void store_u32(uint8_t* p, I v) {
    V::store_u32(p, v.a);
    V::store_u32(p + 4 * V::width, v.b);
  }
  // Bytes of values 0..255: both halves packed together where V can (store_u8_pair), so two or
  // four vectors take one store and a few packs instead of the packs of each.
  static void store_u8(uint8_t* p, I v) {
    if constexpr (requires { V::store_u8_pair(p, v.a, v.b); }) {
      V::store_u8_pair(p, v.a, v.b);
    } else {
      V::store_u8(p, v.a);
      V::store_u8(p + V::width, v.b);
    }
  }
  static void store_u8_pair(uint8_t* p, I x, I y) requires requires(typename V::I q) {
    V::store_u8_quad(p, q, q, q, q);
  }
  { V::store_u8_quad(p, x.a, x.b, y.a, y.b); }
  static void store_rgb(float* p, F r, F g, F b) {
    V::store_rgb(p, r.a, g.a, b.a);
    V::store_rgb(p + 3 * V::width, r.b, g.b, b.b);
  }
};

template <class V, int N>
struct ChainLanesOf {
  static_assert(N > 1 && N % 2 == 0, "a power of two");
  using type = PairLanes<typename ChainLanesOf<V, N / 2>::type>;
};
template <class V>
struct ChainLanesOf<V, 1> {
  using type = V;
};
// N vectors of V side by side (N a power of two): N independent chains a step.
template <class V, int N>
using ChainLanes = typename ChainLanesOf<V, N>::type;

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
