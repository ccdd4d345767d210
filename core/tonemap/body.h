// The tone-mapping body, written once over a lane type (simd/lanes_*.h). Included by the
// tonemap kernel files only (one per instruction set); everything here is in the ISA's namespace
// (simd/isa_namespace.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "simd/isa_namespace.h"
#include "simd/lane_byte.h"
#include "simd/lanes_pair.h"
#include "simd/lanes_scalar.h"
#include "tonemap/kernels.h"

// The per-group steps are inlined into the row loops whatever the compiler's budget says:
// a call would pass the vectors (pairs of them, for PairLanes) through memory.
#define HDRCAST_TONE_INLINE __attribute__((always_inline)) inline
#define HDRCAST_TONE_INLINE_LAMBDA __attribute__((always_inline))

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

// m^(5/12) on [1, 2) in x = m - 1 for the fast method (tools/fit_srgb_polynomial.py: 1.1e-4
// relative).
constexpr float kPow3[4] = {1.00010681f, 0.413177788f, -0.102112412f, 0.0237328149f};
// 255 * 1.055 * 2^(5e/12) for the exponents e = -8 .. -1 of c, at index (127 + e) & 7 (an
// eight-entry table is one permute on AVX2), and for e = -9 apart (printed by python3).
alignas(32) constexpr float kPowScale8[8] = {35.627758f,  47.5573502f, 63.4814453f, 84.7375641f,
                                             113.111076f, 150.985184f, 201.541031f, 26.6906605f};
constexpr float kPowScaleMinus9 = 19.9954033f;
// The same factors at index (127 + e) & 15, e = -9 .. 0 (6 .. 15), for one 16-entry permute;
// e = 0 is c = 1 alone (255 * 1.055), so that table needs no clamp below 1.
alignas(64) constexpr float kPowScale16[16] = {0,
                                               0,
                                               0,
                                               0,
                                               0,
                                               0,
                                               kPowScaleMinus9,
                                               kPowScale8[7],
                                               kPowScale8[0],
                                               kPowScale8[1],
                                               kPowScale8[2],
                                               kPowScale8[3],
                                               kPowScale8[4],
                                               kPowScale8[5],
                                               kPowScale8[6],
                                               269.025f};
constexpr float kSrgbLinearLimit = 0.0031308f;
// Below this, a value may be on the linear segment or (exponent -9) outside the eight-entry
// table: srgb_value's slow case.
constexpr float kSrgbSlowBelow = 0x1p-8f;
// The largest float below 1: the curve's output clamps here, so c = 1 needs no case of its
// own in the eight-entry table (its code, 255, is the same).
constexpr float kBelowOne = 0x1.fffffep-1f;
// m^(5/12) on [1, 2) to 1.8e-6 relative, for the exact method (tools/fit_srgb_polynomial.py).
// With the table above, srgb_value<5> is within 3.9e-4 of the double value over every float
// in [2^-14, 1]; a value whose fraction is within kSrgbTieGuard of a rounding boundary may
// round either way and goes to the table. tests/tonemap_test.cpp checks every float.
constexpr float kPow5[6] = {1.00000179f,   0.416538090f,   -0.119946599f,
                            0.0566142723f, -0.0235101506f, 0.00514348829f};
constexpr float kSrgbTieGuard = 5e-4f;

// The flags a row is mapped with, as compile-time constants: each combination gets its own
// loop without branches, and small enough to keep its constants in registers.
// `Clean`: every input value is finite and non-negative and so is its luminance (clean_input),
// so the curve's clamps of NaN, negative and infinite values are left out; they would change
// nothing.
template <bool Mirror, bool Exact, bool White, bool Clean = false>
struct ToneMode {
  static constexpr bool mirror = Mirror, exact = Exact, white = White, clean = Clean;
};

// Calls f(ToneMode<...>{}) for the combination `p` asks for, with Clean = `clean`.
template <bool Clean, class F>
void with_tone_mode_of(const ToneKernelParams& p, F&& f) {
  if (p.mirror) return f(ToneMode<true, false, false, Clean>{});
  const bool exact = p.srgb == SrgbQuality::exact, white = p.white > 0;
  if (exact && white) return f(ToneMode<false, true, true, Clean>{});
  if (exact) return f(ToneMode<false, true, false, Clean>{});
  if (white) return f(ToneMode<false, false, true, Clean>{});
  return f(ToneMode<false, false, false, Clean>{});
}
template <class F>
void with_tone_mode(const ToneKernelParams& p, F&& f) {
  with_tone_mode_of<false>(p, f);
}
// Whether RGBE pixels decoded with `d` are clean for the curve of `p` (ToneMode::Clean): with no
// scale a channel is (m + offset) 2^(E - 136), at most 255.5 * 2^119, so finite and
// non-negative; with positive weights that sum to at most 1.5 the luminance is finite too and
// 0 only where every channel is, and a finite positive exposure keeps the scale finite.
inline bool clean_input(const ToneKernelParams& p, const RgbeToFloatParams& d) {
  const float sum = p.weights[0] + p.weights[1] + p.weights[2];
  return !d.scaled && d.mantissa_offset >= 0 && d.mantissa_offset <= 1 && p.weights[0] > 0 &&
         p.weights[1] > 0 && p.weights[2] > 0 && sum <= 1.5f && p.exposure > 0 &&
         p.exposure < 3.4028235e38f;
}

// For RGBE rows: the clean modes where clean_input holds.
template <class F>
void with_tone_mode(const ToneKernelParams& p, const RgbeToFloatParams& d, F&& f) {
  if (clean_input(p, d)) return with_tone_mode_of<true>(p, f);
  with_tone_mode_of<false>(p, f);
}

// Whether the exact method takes every code from the table (srgb8_lut) rather than from the
// guarded series: where V has no gather instruction (SSE2), the series' eight-entry lookup is
// four loads anyway, and the table's one lookup costs less than the series around it (on a Zen 5
// core, a 1080p frame from RGBE bytes to sRGB8 in 6.9 ms against 8.8; and less than the fast
// degree-3 series, 6.3-6.5 against 6.7-7.1 ms from float rows). Where gathers are instructions
// the series is faster (AVX2 3.8 against 4.7 ms, AVX-512 1.7 against 2.7). The same codes.
template <class V>
constexpr bool exact_by_table() {
  if constexpr (requires { typename V::Half; }) {
    return exact_by_table<typename V::Half>();
  } else if constexpr (requires { V::gathers_by_loads; }) {
    return V::gathers_by_loads;
  } else {
    return false;
  }
}

template <class V, class M = ToneMode<false, true, true>>
struct ToneBody {
  using F = typename V::F;
  using I = typename V::I;
  // The exact method from the table alone (exact_by_table): no series, so no slow-case test.
  static constexpr bool table_alone = M::exact && exact_by_table<V>();

  // The run-time parameters as vectors, made once a row: the loops keep them in registers
  // (byte stores may alias any memory, so fields read through a reference would be
  // loaded again after every store).
  struct Vecs {
    F exposure, white, inv_white2, w0, w1, w2;
    explicit Vecs(const ToneKernelParams& p)
        : exposure(V::set(p.exposure)),
          white(V::set(p.white)),
          inv_white2(V::set(p.white > 0 ? 1.0f / (p.white * p.white) : 0.0f)),
          w0(V::set(p.weights[0])),
          w1(V::set(p.weights[1])),
          w2(V::set(p.weights[2])) {}
  };

  // Linear display values in [0, 1) (at most kBelowOne) for one group of pixels.
  HDRCAST_TONE_INLINE static void curve(F& r, F& g, F& b, const Vecs& k) {
    const F zero = V::set(0.0f), one = V::set(1.0f);
    if constexpr (M::mirror) {  // the SDK: c *= middle grey / (adapted + 0.001); c /= 1 + c
      F* ch[3] = {&r, &g, &b};
      for (F* c : ch) {
        F x = V::mul(*c, k.exposure);
        if constexpr (!M::clean) x = V::max(x, zero);
        x = V::min(x, V::set(1e30f));
        *c = V::div(x, V::add(one, x));
      }
      return;
    }
    F l = V::add(V::add(V::mul(k.w0, r), V::mul(k.w1, g)), V::mul(k.w2, b));
    if constexpr (!M::clean)
      l = V::min(V::max(l, zero), V::set(3.4028235e38f));  // NaN and negatives 0, +Inf to max
    const F ls = V::min(V::mul(l, k.exposure), V::set(1e30f));
    // Every channel is scaled by s = Ld / L, which keeps the hue. With the white point,
    // Ld = Ls (1 + Ls / Lw^2) / (1 + Ls) (Reinhard 2002 eq. 4) up to Ls = Lw, where it reaches
    // 1; from there on Ld = 1, so Ls / Lw^2 can never overflow. Ls = e L turns both cases
    // into one division: e (1 + Ls / Lw^2) / (1 + Ls), or 1 / L. Without a white point,
    // e / (1 + Ls). L = 0 (black, or a negative sum) gives s = 0.
    F num, den;
    if constexpr (M::white) {
      const auto below = V::lt(ls, k.white);
      num = V::select(below, V::mul(k.exposure, V::add(one, V::mul(ls, k.inv_white2))), one);
      den = V::select(below, V::add(one, ls), l);
    } else {
      num = k.exposure;
      den = V::add(one, ls);
    }
    // Clean, L = 0 gives s = exposure, and every channel is 0 already.
    const F top = V::set(kBelowOne);
    if constexpr (M::clean) {
      const F s = V::div(num, den);
      r = V::min(V::mul(r, s), top);
      g = V::min(V::mul(g, s), top);
      b = V::min(V::mul(b, s), top);
    } else {
      const F s = V::select(V::gt(l, zero), V::div(num, den), zero);
      r = V::min(V::max(V::mul(r, s), zero), top);
      g = V::min(V::max(V::mul(g, s), zero), top);
      b = V::min(V::max(V::mul(b, s), zero), top);
    }
  }

  // 255 (1.055 c^(5/12) - 0.055) + 0.5 (or 255 * 12.92 c + 0.5 on the linear segment) for c in
  // [0, kBelowOne], c = m 2^e: the exponent's factor from the table, the mantissa's from the
  // series of degree 3 (fast) or 5 (exact), the scale and offsets folded into both. Truncated,
  // it is the code.
  // `maybe_linear`: whether some value of the group may lie below kSrgbSlowBelow (false only
  // when the caller has checked that none does): the linear segment, and exponent -9, which
  // shares exponent -1's slot of the eight-entry table.
  // `bias` is added to both segments' offsets (the exact method's guard, see encode).
  // `Fused`: the series' multiply-adds rounded once where the lanes have it (fused_mul_add), for
  // the exact method only: its guard and table make the codes independent of that rounding.
  template <int Degree, bool Fused = false>
  HDRCAST_TONE_INLINE static F srgb_value(F c, bool maybe_linear = true, float bias = 0.0f) {
    const I bits = V::bits(c);
    // m - 1 (below the linear limit, where c may be 0, the power is not used).
    const F x = V::sub(V::mantissa(c), V::set(1.0f));
    // Estrin's scheme: pairs (c0 + c1 x), (c2 + c3 x), ... combined by powers of x^2, so the
    // dependency chain stays short (all but AVX2's exact series, below).
    F poly;
    if constexpr (Degree == 3) {
      const F x2 = V::mul(x, x);
      const F p01 = V::add(V::set(kPow3[0]), V::mul(V::set(kPow3[1]), x));
      const F p23 = V::add(V::set(kPow3[2]), V::mul(V::set(kPow3[3]), x));
      poly = V::add(p01, V::mul(x2, p23));
    } else if constexpr (Fused && !V::permute16) {
      static_assert(Degree == 5);
      // On AVX2, Horner's five multiply-adds, where Estrin's pairs take seven products: two
      // fewer operations for the multiply units, and the rows' many independent groups hide
      // the longer chain (two 1920-pixel rows from RGBE, 5.71-5.72 against 5.91-5.94 us on a
      // Zen 5 core). AVX-512's RGBE rows, which are not software-pipelined, wait on the chain
      // instead (2.92-2.98 against 2.83-2.91 us), so they keep Estrin's pairs.
      poly = mul_add<true>(V::set(kPow5[5]), x, V::set(kPow5[4]));
      poly = mul_add<true>(poly, x, V::set(kPow5[3]));
      poly = mul_add<true>(poly, x, V::set(kPow5[2]));
      poly = mul_add<true>(poly, x, V::set(kPow5[1]));
      poly = mul_add<true>(poly, x, V::set(kPow5[0]));
    } else {
      static_assert(Degree == 5);
      const F x2 = V::mul(x, x);
      const F p01 = mul_add<Fused>(V::set(kPow5[1]), x, V::set(kPow5[0]));
      const F p23 = mul_add<Fused>(V::set(kPow5[3]), x, V::set(kPow5[2]));
      const F p45 = mul_add<Fused>(V::set(kPow5[5]), x, V::set(kPow5[4]));
      poly = mul_add<Fused>(V::mul(x2, x2), p45, mul_add<Fused>(x2, p23, p01));
    }
    // The exponent's factor: one 16-entry permute where the lanes have one (AVX-512's vpermps
    // spans 16 floats); elsewhere the eight-entry table, and a blend for e = -9 in the slow
    // case. The same numbers.
    F t;
    if constexpr (V::permute16) {
      t = V::lookup16(kPowScale16, V::srl(bits, 23));
    } else {
      t = V::lookup8(kPowScale8, V::srl(bits, 23));
      if (maybe_linear) t = V::select(V::lt(c, V::set(kSrgbSlowBelow)), V::set(kPowScaleMinus9), t);
    }
    const F power =
        mul_add<Fused>(poly, t, V::set(0.5f - 255.0f * 0.055f + bias));  // at most 255.5 + bias
    // The linear segment (codes up to 10) only when some value of the group is on it.
    if (!maybe_linear) return power;
    const auto on_linear = V::le(c, V::set(kSrgbLinearLimit));
    if (!V::any(on_linear)) return power;
    const F linear = V::add(V::mul(c, V::set(12.92f * 255.0f)), V::set(0.5f + bias));
    return V::select(on_linear, linear, power);
  }

  // a b + c: fused when asked for and the lanes have it, else a product and a sum as on the
  // scalar lanes.
  template <bool Fused>
  HDRCAST_TONE_INLINE static F mul_add(F a, F b, F c) {
    if constexpr (Fused && requires { V::fused_mul_add(a, b, c); }) {
      return V::fused_mul_add(a, b, c);
    } else {
      return V::add(V::mul(a, b), c);
    }
  }

  // The exact table (srgb8_lut): one lookup and one compare per value.
  HDRCAST_TONE_INLINE static I table_code(F c, const uint32_t* lut) {
    const I bits = V::bits(V::max(c, V::from_bits(V::seti(int32_t(kSrgbLutFirstBits)))));
    const I entry = V::gather_i(reinterpret_cast<const int32_t*>(lut),
                                V::srl(V::subi(bits, V::seti(int32_t(kSrgbLutFirstBits))), 15));
    const I below =
        V::mask_bits(V::lti(V::andi(bits, V::seti(0x7fff)), V::andi(entry, V::seti(0xffff))));
    return V::addi(V::srl(entry, 16), below);  // below is -1 or 0
  }

  // 8-bit code of linear c in [0, 1]: the SDK's rounding in mirror mode; in exact mode the
  // degree-5 series with a guard around every rounding boundary (within kSrgbTieGuard of one,
  // the group takes the table instead, so every code is correctly rounded), or the table alone
  // on lanes that gather by loads (exact_by_table); the degree-3 series in fast mode.
  // `Q` is I, or F for the code as a whole float (float_codes lanes: a floor where I truncates).
  template <class Q = I>
  HDRCAST_TONE_INLINE static Q encode(F c, const uint32_t* lut, bool maybe_linear = true) {
    if constexpr (M::mirror) {
      (void)lut;
      (void)maybe_linear;
      return whole(V::add(V::mul(c, V::set(255.0f)), V::set(0.5f)), Q{});
    } else if constexpr (table_alone) {
      (void)maybe_linear;
      return table_code_like(Q{}, c, lut);
    } else if constexpr (M::exact) {
      // The series plus kSrgbTieGuard: where its fraction is at least twice the guard, the
      // unbiased value (within the guard of the true one) has the same integer part.
      const F v = srgb_value<5, true>(c, maybe_linear, kSrgbTieGuard);
      const Q code = whole(v, Q{});
      const auto near = V::lt(fraction(v, code), V::set(2.0f * kSrgbTieGuard));
      // Otherwise the table, for just the vectors that need it (about 0.1 % of values).
      return table_code_where(near, c, code, lut);
    } else {
      (void)lut;
      return whole(srgb_value<3>(c, maybe_linear), Q{});
    }
  }
  // The whole part of v >= 0 as an integer (truncation), or as a whole float (floor).
  HDRCAST_TONE_INLINE static I whole(F v, I) { return V::trunc(v); }
  HDRCAST_TONE_INLINE static F whole(F v, F) { return V::floor(v); }

  // Whether the YUV rows take the codes as whole floats (encode<F>, ycc_of_float_codes):
  // where the lanes round to a whole float in one instruction and fuse multiply-adds. The
  // colour conversion is then nine fused multiply-adds, where the 16-bit products take some
  // twenty operations, and the exact method's fraction test needs no conversion back.
  static constexpr bool float_codes = requires(F x) {
    V::floor(x);
    V::fused_mul_add(x, x, x);
  };

  // ycc from whole-float codes, the same numbers: libjpeg's factors over 2^16 are exact floats,
  // and every product and partial sum is a multiple of 2^-16 below 256 in magnitude (24 bits),
  // so each fused multiply-add is exact and truncation does what the shift did.
  HDRCAST_TONE_INLINE static void ycc_of_float_codes(F r, F g, F b, I& y, I& cbcr) {
    const auto fma = [](F a, float k, F c) { return V::fused_mul_add(a, V::set(k), c); };
    constexpr float s = 0x1p-16f;
    const F yf = fma(b, 7471 * s, fma(g, 38470 * s, fma(r, 19595 * s, V::set(0.5f))));
    const F chroma_bias = V::set(128.0f + 32767 * s);
    const F cb = fma(b, 0.5f, fma(g, -21709 * s, fma(r, -11059 * s, chroma_bias)));
    const F cr = fma(b, -5329 * s, fma(g, -27439 * s, fma(r, 0.5f, chroma_bias)));
    y = V::trunc(yf);
    cbcr = V::ori(V::trunc(cb), V::sll(V::trunc(cr), 16));
  }

  // `code` where no lane is `near`, else the table's code, decided for each vector of V alone
  // (a chain of them, simd/lanes_pair.h, splits down to its vectors). `Code` is I, or F for
  // whole-float codes (encode<F>).
  template <class Code>
  HDRCAST_TONE_INLINE static Code table_code_where(typename V::M near, F c, Code code,
                                                   const uint32_t* lut) {
    if constexpr (requires { typename V::Half; }) {
      using H = ToneBody<typename V::Half, M>;
      return {H::table_code_where(near.a, c.a, code.a, lut),
              H::table_code_where(near.b, c.b, code.b, lut)};
    } else {
      return V::any(near) ? table_code_like(code, c, lut) : code;
    }
  }
  // table_code as an integer, or as a whole float where the codes are whole floats.
  static I table_code_like(I, F c, const uint32_t* lut) { return table_code(c, lut); }
  static F table_code_like(F, F c, const uint32_t* lut) { return V::to_float(table_code(c, lut)); }

  // v - trunc(v) for v >= 0 (exact in float): one vreduceps where the lanes have it.
  HDRCAST_TONE_INLINE static F fraction(F v, I code) {
    if constexpr (requires { V::fraction(v); }) {
      (void)code;
      return V::fraction(v);
    } else {
      return V::sub(v, V::to_float(code));
    }
  }
  HDRCAST_TONE_INLINE static F fraction(F v, F code) { return V::sub(v, code); }  // whole floats

  // A group's display values: the curve, then the bloom row when there is one.
  HDRCAST_TONE_INLINE static void display(F& r, F& g, F& b, const Vecs& k, const float* add) {
    curve(r, g, b, k);
    if (add) add_row(add, r, g, b);
  }

  // The 8-bit codes of a group's display values. `Q` is I, or F for whole-float codes
  // (encode<F>).
  template <class Q>
  HDRCAST_TONE_INLINE static void encode_rgb(F r, F g, F b, const uint32_t* lut, Q& qr, Q& qg,
                                             Q& qb) {
    // One test for srgb_value's slow case for the three channels (they are rarely in it); the
    // mirror has no sRGB curve and skips it.
    bool maybe_linear = false;
    if constexpr (!M::mirror && !table_alone)
      maybe_linear = V::any(V::lt(V::min(V::min(r, g), b), V::set(kSrgbSlowBelow)));
    qr = encode<Q>(r, lut, maybe_linear);
    qg = encode<Q>(g, lut, maybe_linear);
    qb = encode<Q>(b, lut, maybe_linear);
  }

  // The 8-bit codes of one group: display, then encode_rgb.
  template <class Q>
  HDRCAST_TONE_INLINE static void codes(F r, F g, F b, const Vecs& k, const float* add,
                                        const uint32_t* lut, Q& qr, Q& qg, Q& qb) {
    display(r, g, b, k, add);
    encode_rgb(r, g, b, lut, qr, qg, qb);
  }

  // Bloom: added after the curve, clamped again to kBelowOne.
  static void add_row(const float* add, F& r, F& g, F& b) {
    F ar, ag, ab;
    V::load_rgb(add, ar, ag, ab);
    const F top = V::set(kBelowOne);
    r = V::min(V::add(r, ar), top);
    g = V::min(V::add(g, ag), top);
    b = V::min(V::add(b, ab), top);
  }

  static I pack_rgbx(I r, I g, I b) {
    return V::ori(V::ori(r, V::sll(g, 8)), V::ori(V::sll(b, 16), V::seti(int32_t(0xff000000u))));
  }

  // RGBE pixels to linear floats as rgbe_to_float does, with E < 10 (values below 2^-126)
  // taken as 0 so no subnormal arithmetic is needed.
  HDRCAST_TONE_INLINE static void decode_rgbe(I px, F& r, F& g, F& b, const RgbeToFloatParams& d) {
    F f;
    if constexpr (requires { V::subs_u8(px, px); }) {
      // E - 9 saturated at 0 is the exponent field of 2^(E - 136), and 0 (the float 0) for
      // every E below 10: one byte subtraction where the compare and select took three steps.
      f = V::from_bits(V::sll(V::srl(V::subs_u8(px, V::seti(9 << 24)), 24), 23));
    } else {
      const I e = V::srl(px, 24);
      const auto tiny = V::lti(e, V::seti(10));
      f = V::select(tiny, V::set(0.0f), V::from_bits(V::sll(V::addi(e, V::seti(127 - 136)), 23)));
    }
    // (m + offset) f as m f + offset f: the products and the sum are exact (m a byte, f a power
    // of two, the offset 0 or 1/2), so it is the same number, fused or not.
    const F off = V::mul(V::set(d.mantissa_offset), f);
    r = mul_add<true>(V::to_float(byte_of_lanes<V>(px, 0)), f, off);
    g = mul_add<true>(V::to_float(byte_of_lanes<V>(px, 1)), f, off);
    b = mul_add<true>(V::to_float(byte_of_lanes<V>(px, 2)), f, off);
    if (d.scaled) {
      r = V::mul(r, V::set(d.scale[0]));
      g = V::mul(g, V::set(d.scale[1]));
      b = V::mul(b, V::set(d.scale[2]));
    }
  }

  // JFIF Y, Cb and Cr of 8-bit codes, exactly libjpeg's fixed point (SCALEBITS 16), in the
  // pairs of 16-bit products pmaddwd sums, as libjpeg-turbo's SIMD converters arrange them:
  //   Y  = (19595 R + 22086 G + 7471 B + 16384 G + 2^15) >> 16   (22086 + 16384 = FIX(0.587))
  //   Cb = (-11059 R - 21709 G + 2^15 B + 2^23 + 2^15 - 1) >> 16
  //   Cr = (-27439 G - 5329 B + 2^15 R + 2^23 + 2^15 - 1) >> 16
  // Every sum is non-negative and below 2^24. `cbcr` holds Cb in its low 16 bits and Cr in its
  // high 16 (each at most 255, so the sums of four pixels stay apart): one word a pixel to
  // store and to add, where two were.
  static void ycc(I r, I g, I b, I& y, I& cbcr) {
    const I g_hi = V::sll(g, 16), b_hi = V::sll(b, 16);
    const I rg = V::ori(r, g_hi), bg = V::ori(b, g_hi), gb = V::ori(g, b_hi);
    const I ky1 = V::seti(19595 | (22086 << 16)), ky2 = V::seti(7471 | (16384 << 16));
    const I kcb = V::seti(int32_t(uint32_t(-11059 & 0xffff) | (uint32_t(-21709 & 0xffff) << 16)));
    const I kcr = V::seti(int32_t(uint32_t(-27439 & 0xffff) | (uint32_t(-5329 & 0xffff) << 16)));
    const I chroma_bias = V::seti((128 << 16) + 32767);
    y = V::srl(V::addi(V::addi(V::madd16(rg, ky1), V::madd16(bg, ky2)), V::seti(32768)), 16);
    const I cb = V::srl(V::addi(V::addi(V::madd16(rg, kcb), V::sll(b, 15)), chroma_bias), 16);
    const I cr_high = V::andi(V::addi(V::addi(V::madd16(gb, kcr), V::sll(r, 15)), chroma_bias),
                              V::seti(int32_t(0xffff0000u)));
    cbcr = V::ori(cb, cr_high);
  }
};

// How many vectors of V a row runs a step (simd/lanes_pair.h), as independent chains. The curve
// and the sRGB series are one long dependent chain each (a divide, then some twenty
// operations in a row), so one vector a step leaves the core waiting on latency, and more
// chains than the registers hold spill. Measured on a Zen 5 core with the L1-resident row of
// bench/tonemap_kernels_bench.cpp, ns per 1920-pixel row for 1, 2, 4 and 8 chains:
//   exact AVX-512 2855, 1997, 1481, 1499; AVX2 6638, 4540, 3594, 4074; SSE2 14437, 11689, 8755,
//   9550 mirror (1, 2, 4 chains) AVX-512 607, 546, 518; AVX2 1291, 1207, 1176; SSE2 2266, 2194,
//   2132
// So four for the series on every width (eight were no faster on the row and slower on whole
// frames), two for the short mirror.
template <class V>
constexpr int tone_chains(bool series) {
  if (V::width == 1) return 1;
  return series ? 4 : 2;
}

// The lane type a row of V runs on: tone_chains vectors of V side by side.
template <class V, bool Series>
using ToneStepLanes = ChainLanes<V, tone_chains<V>(Series)>;

// Whether V splits RGB more cheaply when its lanes may hold the pixels in another order
// (Avx512Lanes: blends and one-source permutes), and puts per-pixel words back in order.
template <class V>
constexpr bool has_unordered_rgb = requires(const float* p, typename V::F f, typename V::I i) {
  V::load_rgb_unordered(p, f, f, f);
  V::to_pixel_order(i);
};

// Codes for pixels [0, n) of a row into packed RGBX words, `load(i, r, g, b)` giving the
// linear input of the group at pixel i; the remainder on the scalar lanes. `Unordered`:
// `load` gives the planes in V::load_rgb_unordered's lane order, and the packed words go back
// to pixel order before the store.
template <class V, class M, bool Unordered = false, class Load, class LoadOne>
void codes_body(uint32_t* out, int n, const ToneKernelParams& p, Load load, LoadOne load_one) {
  using B = ToneBody<V, M>;
  const typename B::Vecs k(p);
  const uint32_t* lut = srgb8_lut();
  const float* add = p.add;
  int i = 0;
  for (; i + V::width <= n; i += V::width) {
    typename V::F r, g, b;
    typename V::I qr, qg, qb;
    load(i, r, g, b);
    B::codes(r, g, b, k, add ? add + 3 * size_t(i) : nullptr, lut, qr, qg, qb);
    typename V::I words = B::pack_rgbx(qr, qg, qb);
    if constexpr (Unordered) words = V::to_pixel_order(words);
    V::store_u32(reinterpret_cast<uint8_t*>(out + i), words);
  }
  if constexpr (V::width > 1) {
    if (i < n) {
      auto shifted = [load_one, i](int j, float& r, float& g, float& b) {
        load_one(i + j, r, g, b);
      };
      ToneKernelParams rest = p;
      if (rest.add) rest.add += 3 * size_t(i);
      codes_body<ScalarLanes, M>(out + i, n - i, rest, shifted, shifted);
    }
  } else {
    (void)load_one;
  }
}

// A bloom row (p.add) is read in pixel order, so only rows without one split unordered.
template <class V>
void float_to_rgbx_body(const float* rgb, uint8_t* out, int count, const ToneKernelParams& p) {
  const auto load_one = [rgb](int i, float& r, float& g, float& b) {
    r = rgb[3 * size_t(i)];
    g = rgb[3 * size_t(i) + 1];
    b = rgb[3 * size_t(i) + 2];
  };
  if constexpr (has_unordered_rgb<V>) {
    if (!p.add) {
      with_tone_mode(p, [&](auto mode) {
        codes_body<V, decltype(mode), true>(
            reinterpret_cast<uint32_t*>(out), count, p,
            [rgb](int i, typename V::F& r, typename V::F& g, typename V::F& b) {
              V::load_rgb_unordered(rgb + 3 * size_t(i), r, g, b);
            },
            load_one);
      });
      return;
    }
  }
  with_tone_mode(p, [&](auto mode) {
    codes_body<V, decltype(mode)>(
        reinterpret_cast<uint32_t*>(out), count, p,
        [rgb](int i, typename V::F& r, typename V::F& g, typename V::F& b) {
          V::load_rgb(rgb + 3 * size_t(i), r, g, b);
        },
        load_one);
  });
}

template <class V>
void rgbe_to_rgbx_body(const uint8_t* rgbe, uint8_t* out, int count, const ToneKernelParams& p,
                       const RgbeToFloatParams& decode) {
  const RgbeToFloatParams d = decode;
  with_tone_mode(p, d, [&](auto mode) {
    codes_body<V, decltype(mode)>(
        reinterpret_cast<uint32_t*>(out), count, p,
        [rgbe, d](int i, typename V::F& r, typename V::F& g, typename V::F& b) {
          ToneBody<V>::decode_rgbe(V::load_rgbe(rgbe + 4 * size_t(i)), r, g, b, d);
        },
        [rgbe, d](int i, float& r, float& g, float& b) {
          ToneBody<ScalarLanes>::decode_rgbe(ScalarLanes::load_rgbe(rgbe + 4 * size_t(i)), r, g, b,
                                             d);
        });
  });
}

// A row's pixel group at i, from float RGB or from RGBE bytes decoded as `d` says.
template <class V>
HDRCAST_TONE_INLINE void load_pixels(const float* row, size_t i, typename V::F& r, typename V::F& g,
                                     typename V::F& b, const RgbeToFloatParams&) {
  V::load_rgb(row + 3 * i, r, g, b);
}
template <class V>
HDRCAST_TONE_INLINE void load_pixels(const uint8_t* row, size_t i, typename V::F& r,
                                     typename V::F& g, typename V::F& b,
                                     const RgbeToFloatParams& d) {
  ToneBody<V>::decode_rgbe(V::load_rgbe(row + 4 * i), r, g, b, d);
}
constexpr size_t pixel_stride(const float*) {
  return 3;
}
constexpr size_t pixel_stride(const uint8_t*) {
  return 4;
}

// Whether lanes V make the 2x2 chroma means of a step in registers (two vectors of
// Avx512Lanes at a time), and the step that does: the second row's column sums go straight to
// U and V instead of back to the scratch row and through downsample_column_sums.
template <class H>
concept makes_chroma_blocks_of_two = requires(uint8_t* p, typename H::I x) {
  H::template store_chroma_blocks<false>(p, p, x, x);
};
template <class V>
struct ChromaBlocks : std::false_type {};
template <class H>
struct ChromaBlocks<PairLanes<H>>
    : std::bool_constant<makes_chroma_blocks_of_two<H> || ChromaBlocks<H>::value> {};

template <bool Unordered, class H>
void store_chroma_blocks(uint8_t* u, uint8_t* v, const typename PairLanes<H>::I& sums) {
  if constexpr (makes_chroma_blocks_of_two<H>) {
    H::template store_chroma_blocks<Unordered>(u, v, sums.a, sums.b);
  } else {
    store_chroma_blocks<Unordered, typename H::Half>(u, v, sums.a);
    store_chroma_blocks<Unordered, typename H::Half>(u + H::width / 2, v + H::width / 2, sums.b);
  }
}

// Whether yuv_row_body runs a row of lanes V in mode M from Src software-pipelined: the next
// group's display values (the curve, with its division) computed beside this group's encode
// (the series and the colour conversion), so that two independent chains are in flight where
// more chains a step would spill. Measured with bench/tonemap_kernels_bench.cpp on a Zen 5
// core, ns per two 1920-pixel rows (fastest of 5, two alternating rounds), plain / pipelined:
//                 SSE2          AVX2         AVX-512
//   exact float   11450 / 11110  6160 / 5690  2840 / 2710
//   exact RGBE    12170 / 11680  6810 / 6020  2870 / 3310 (an earlier form of the loop)
//   mirror float   6940 / 5300   3060 / 2690  1410 / 1180
//   mirror RGBE    7945 / 5890   3145 / 2840  1620 / 1385
// So everywhere but the AVX-512 lanes (permute16) from RGBE bytes with the sRGB series. Whole
// frames in the pipeline gained less (docs/benchmarks/2026-12-22-pipelined-yuv-rows.md).
template <class V, class M, class Src>
constexpr bool pipelined_rows() {
  return M::mirror || !(V::permute16 && std::is_same_v<Src, uint8_t>);
}

// One row: its Y codes, and its Cb and Cr per column (packed as ToneBody::ycc packs them)
// stored (`first`) or added to what the row above left (the column sums libjpeg's 2x2 mean
// divides). The codes go straight from the
// registers into the colour conversion; the remainder on the scalar lanes. `Unordered` (float
// rows where V has the split, simd/lanes_avx512.h): the planes come in load_rgb_unordered's lane
// order, which the first row's sums keep (the second row's lanes match them); Y, and the
// sums once complete, go back to pixel order. With `u` and `v` (the second row, where
// ChromaBlocks<V>), the vector steps write their chroma means there instead of the sums, and
// the scalar remainder leaves its sums for downsample_column_sums. Returns the pixels whose
// chroma means it wrote (0 without `u`, or without ChromaBlocks<V>), a whole number of steps.
template <class V, class M, bool Unordered = false, class Src>
int yuv_row_body(const Src* row, uint8_t* y, int32_t* cbcr, int n, bool first,
                 const ToneKernelParams& p, const float* add, const RgbeToFloatParams& decode,
                 uint8_t* u = nullptr, uint8_t* v = nullptr) {
  using B = ToneBody<V, M>;
  using I = typename V::I;
  const typename B::Vecs k(p);
  const RgbeToFloatParams d = decode;
  const uint32_t* lut = srgb8_lut();
  auto in_order = [](I words) {
    if constexpr (Unordered) return V::to_pixel_order(words);
    return words;
  };
  using F = typename V::F;
  // A group's display values (ToneBody::display) from its pixels.
  const auto display = [&](int at, F& r, F& g, F& b) HDRCAST_TONE_INLINE_LAMBDA {
    if constexpr (Unordered) {
      V::load_rgb_unordered(row + 3 * size_t(at), r, g, b);
    } else {
      load_pixels<V>(row, size_t(at), r, g, b, d);
    }
    B::display(r, g, b, k, add ? add + 3 * size_t(at) : nullptr);
  };
  // Their codes, Y and the chroma sums or means.
  const auto finish = [&](int at, F r, F g, F b) HDRCAST_TONE_INLINE_LAMBDA {
    I yv, chroma;
    if constexpr (B::float_codes) {
      F fr, fg, fb;
      B::encode_rgb(r, g, b, lut, fr, fg, fb);
      B::ycc_of_float_codes(fr, fg, fb, yv, chroma);
    } else {
      I qr, qg, qb;
      B::encode_rgb(r, g, b, lut, qr, qg, qb);
      B::ycc(qr, qg, qb, yv, chroma);
    }
    V::store_u8(y + at, in_order(yv));
    if (first) return V::store_i(cbcr + at, chroma);
    const I sums = V::addi(V::load_i(cbcr + at), chroma);
    if constexpr (ChromaBlocks<V>::value) {
      if (u) return store_chroma_blocks<Unordered, typename V::Half>(u + at / 2, v + at / 2, sums);
    }
    V::store_i(cbcr + at, in_order(sums));
  };
  int i = 0;
  if constexpr (pipelined_rows<V, M, Src>()) {
    // The next group's display values beside this group's encode, two independent
    // computations side by side.
    if (V::width <= n) {
      F r, g, b;
      display(0, r, g, b);
      for (; i + 2 * V::width <= n; i += V::width) {
        F next_r, next_g, next_b;
        display(i + V::width, next_r, next_g, next_b);
        finish(i, r, g, b);
        r = next_r;
        g = next_g;
        b = next_b;
      }
      finish(i, r, g, b);
      i += V::width;
    }
  } else {
    for (; i + V::width <= n; i += V::width) {
      F r, g, b;
      display(i, r, g, b);
      finish(i, r, g, b);
    }
  }
  const int blocked = ChromaBlocks<V>::value && u && !first ? i : 0;
  if constexpr (V::width > 1) {
    if (i < n)
      yuv_row_body<ScalarLanes, M>(row + pixel_stride(row) * size_t(i), y + i, cbcr + i, n - i,
                                   first, p, add ? add + 3 * size_t(i) : nullptr, d);
  }
  return blocked;
}

// Linear values to codes with the encode of mode M; the remainder on the scalar lanes.
template <class V, class M>
void encode_srgb8_body(const float* linear, uint8_t* codes, int n) {
  const uint32_t* lut = srgb8_lut();
  int i = 0;
  for (; i + V::width <= n; i += V::width) {
    const typename V::F c = V::min(V::max(V::load_f(linear + i), V::set(0.0f)), V::set(kBelowOne));
    V::store_u8(codes + i, ToneBody<V, M>::encode(c, lut));
  }
  if constexpr (V::width > 1) {
    if (i < n) encode_srgb8_body<ScalarLanes, M>(linear + i, codes + i, n - i);
  }
}

// libjpeg's h2v2_downsample from packed Cb and Cr column sums of two rows, the right edge
// replicated to an even width: (a + b + 1 + (c & 1)) >> 2 over each 2x2 block, for Cb from the
// low halves and Cr from the high.
inline void downsample_column_sums(const int32_t* sums, uint8_t* u, uint8_t* v, int count) {
  const int pairs = count / 2;  // whole 2x2 blocks: a plain loop the compiler vectorises
  const auto put = [u, v](int c, uint32_t block) {  // block c's four packed sums
    const uint32_t bias = 1 + uint32_t(c & 1);
    u[c] = uint8_t(((block & 0xffff) + bias) >> 2);
    v[c] = uint8_t(((block >> 16) + bias) >> 2);
  };
  for (int c = 0; c < pairs; ++c) put(c, uint32_t(sums[2 * c]) + uint32_t(sums[2 * c + 1]));
  if (count & 1)
    put(pairs, 2 * uint32_t(sums[count - 1]));  // an odd width: the last column stands for two
}

// Two rows to Y, U and V.
template <class V, class Src>
void to_yuv420_body(const Src* row0, const Src* row1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                    uint8_t* v, int count, const ToneKernelParams& p, const RgbeToFloatParams& d,
                    int32_t* scratch) {
  int32_t* cbcr = scratch;
  int blocked = 0;  // pixels whose chroma means the second row wrote already
  const auto rows = [&](auto mode) {
    using Mode = decltype(mode);
    using W = ToneStepLanes<V, !Mode::mirror>;
    if constexpr (std::is_same_v<Src, float> && has_unordered_rgb<W>) {
      if (!p.add && !p.add_second_row) {
        yuv_row_body<W, Mode, true>(row0, y0, cbcr, count, true, p, nullptr, d);
        blocked = yuv_row_body<W, Mode, true>(row1, y1, cbcr, count, false, p, nullptr, d, u, v);
        return;
      }
    }
    yuv_row_body<W, Mode>(row0, y0, cbcr, count, true, p, p.add, d);
    blocked = yuv_row_body<W, Mode>(row1, y1, cbcr, count, false, p, p.add_second_row, d, u, v);
  };
  if constexpr (std::is_same_v<Src, uint8_t>) {
    with_tone_mode(p, d, rows);
  } else {
    with_tone_mode(p, rows);
  }
  // The rest (all of it without ChromaBlocks); `blocked` is a whole number of steps, so the
  // blocks' parity (c & 1) is the same counted from there.
  downsample_column_sums(cbcr + blocked, u + blocked / 2, v + blocked / 2, count - blocked);
}

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
