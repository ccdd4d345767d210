// The tone-mapping body, written once over a lane type (lanes_*.h). Included by the three
// tonemap kernel files only; everything here has internal linkage.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lanes_scalar.h"
#include "tonemap_kernels.h"

namespace hdrcast {
namespace {

// m^(5/12) on [1, 2) in x = m - 1 for the fast method (tools/fit_srgb_polynomial.py: 1.1e-4 relative).
constexpr float kPow3[4] = {1.00010681f, 0.413177788f, -0.102112412f, 0.0237328149f};
// 2^(5e/12) for e = -9 .. 0, the exponents of c in [0.0031308, 1] (printed by python3).
// Padded to 16 so the AVX2 lookup may load two full vectors.
alignas(32) const float kPowExponent[16] = {
    0.07432544469f, 0.09921256575f, 0.1324328868f, 0.1767766953f, 0.2359685782f,
    0.3149802625f, 0.4204482076f, 0.5612310242f, 0.7491535384f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
constexpr float kSrgbLinearLimit = 0.0031308f;

// The flags a row is mapped with, as compile-time constants: each combination gets its own
// loop without branches, and small enough to keep its constants in registers.
template <bool Mirror, bool Exact, bool White>
struct ToneMode {
  static constexpr bool mirror = Mirror, exact = Exact, white = White;
};

// Calls f(ToneMode<...>{}) for the combination `p` asks for.
template <class F>
void with_tone_mode(const ToneKernelParams& p, F&& f) {
  if (p.mirror) return f(ToneMode<true, false, false>{});
  const bool exact = p.srgb == SrgbQuality::exact, white = p.white > 0;
  if (exact && white) return f(ToneMode<false, true, true>{});
  if (exact) return f(ToneMode<false, true, false>{});
  if (white) return f(ToneMode<false, false, true>{});
  return f(ToneMode<false, false, false>{});
}

template <class V, class M = ToneMode<false, true, true>>
struct ToneBody {
  using F = typename V::F;
  using I = typename V::I;

  // Linear display values in [0, 1] for one group of pixels.
  static void curve(F& r, F& g, F& b, const ToneKernelParams& p) {
    const F zero = V::set(0.0f), one = V::set(1.0f);
    if constexpr (M::mirror) {  // the SDK: c *= middle grey / (adapted + 0.001); c /= 1 + c
      F* ch[3] = {&r, &g, &b};
      for (F* c : ch) {
        F x = V::min(V::max(V::mul(*c, V::set(p.exposure)), zero), V::set(1e30f));
        *c = V::div(x, V::add(one, x));
      }
      return;
    }
    F l = V::add(V::add(V::mul(V::set(p.weights[0]), r), V::mul(V::set(p.weights[1]), g)),
                 V::mul(V::set(p.weights[2]), b));
    l = V::min(V::max(l, zero), V::set(3.4028235e38f));  // NaN and negatives 0, +Inf to max
    const F ls = V::min(V::mul(l, V::set(p.exposure)), V::set(1e30f));
    // Every channel is scaled by s = Ld / L, which keeps the hue. With the white point,
    // Ld = Ls (1 + Ls / Lw^2) / (1 + Ls) (Reinhard 2002 eq. 4) up to Ls = Lw, where it reaches
    // 1; from there on Ld = 1, so Ls / Lw^2 can never overflow. Ls = e L turns both cases
    // into one division: e (1 + Ls / Lw^2) / (1 + Ls), or 1 / L. Without a white point,
    // e / (1 + Ls). L = 0 (black, or a negative sum) gives s = 0.
    F num, den;
    if constexpr (M::white) {
      const auto below = V::lt(ls, V::set(p.white));
      num = V::select(below, V::mul(V::set(p.exposure), V::add(one, V::mul(ls, V::set(1.0f / (p.white * p.white))))), one);
      den = V::select(below, V::add(one, ls), l);
    } else {
      num = V::set(p.exposure);
      den = V::add(one, ls);
    }
    const F s = V::select(V::gt(l, zero), V::div(num, den), zero);
    r = V::min(V::max(V::mul(r, s), zero), one);
    g = V::min(V::max(V::mul(g, s), zero), one);
    b = V::min(V::max(V::mul(b, s), zero), one);
  }

  // 8-bit code of linear c in [0, 1]: the SDK's rounding in mirror mode, the exact table
  // (correctly rounded, srgb8_lut) or the degree-3 series (fast).
  static I encode(F c, const ToneKernelParams& p, const uint32_t* lut) {
    const F half = V::set(0.5f), scale = V::set(255.0f);
    if constexpr (M::mirror) {
      (void)p;
      return V::trunc(V::add(V::mul(c, scale), half));
    } else {
    if constexpr (M::exact) {
      // The exact table (srgb8_lut): one lookup and one compare per value, no series.
      (void)half;
      (void)scale;
      const I bits = V::bits(V::max(c, V::from_bits(V::seti(int32_t(kSrgbLutFirstBits)))));
      const I entry = V::gather_i(reinterpret_cast<const int32_t*>(lut), V::srl(V::subi(bits, V::seti(int32_t(kSrgbLutFirstBits))), 15));
      const I below = V::mask_bits(V::lti(V::andi(bits, V::seti(0x7fff)), V::andi(entry, V::seti(0xffff))));
      return V::addi(V::srl(entry, 16), below);  // below is -1 or 0
    } else {
    const F cp = V::max(c, V::set(kSrgbLinearLimit));
    const I bits = V::bits(cp);
    const I e = V::subi(V::srl(bits, 23), V::seti(127 - 9));  // e + 9, in 0 .. 9
    const F x = V::sub(V::from_bits(V::ori(V::andi(bits, V::seti(0x007fffff)), V::seti(0x3f800000))),
                       V::set(1.0f));
    // Estrin's scheme: pairs (c0 + c1 x), (c2 + c3 x), ... combined by powers of x^2, so the
    // dependency chain is three or four operations deep instead of Horner's six or ten.
    const F x2 = V::mul(x, x);
    const F p01 = V::add(V::set(kPow3[0]), V::mul(V::set(kPow3[1]), x));
    const F p23 = V::add(V::set(kPow3[2]), V::mul(V::set(kPow3[3]), x));
    const F poly = V::add(p01, V::mul(x2, p23));
    const F power = V::sub(V::mul(V::set(1.055f), V::mul(poly, V::lookup(kPowExponent, e))), V::set(0.055f));
    const F v = V::select(V::le(c, V::set(kSrgbLinearLimit)), V::mul(V::set(12.92f), c), power);
    const F unclamped = V::add(V::mul(v, scale), half);
    return V::trunc(V::min(unclamped, V::set(255.0f)));
    }
    }
  }

  // Bloom: added after the curve, clamped again to 1.
  static void add_row(const float* add, F& r, F& g, F& b) {
    F ar, ag, ab;
    V::load_rgb(add, ar, ag, ab);
    const F one = V::set(1.0f);
    r = V::min(V::add(r, ar), one);
    g = V::min(V::add(g, ag), one);
    b = V::min(V::add(b, ab), one);
  }

  static I pack_rgbx(I r, I g, I b) {
    return V::ori(V::ori(r, V::sll(g, 8)), V::ori(V::sll(b, 16), V::seti(int32_t(0xff000000u))));
  }

  // RGBE pixels to linear floats as rgbe_to_float does, with E < 10 (values below 2^-126)
  // taken as 0 so no subnormal arithmetic is needed.
  static void decode_rgbe(I px, F& r, F& g, F& b, const RgbeToFloatParams& d) {
    const I e = V::srl(px, 24);
    const auto tiny = V::lti(e, V::seti(10));
    const F f = V::select(tiny, V::set(0.0f), V::from_bits(V::sll(V::addi(e, V::seti(127 - 136)), 23)));
    const I mask = V::seti(0xff);
    const F off = V::set(d.mantissa_offset);
    r = V::mul(V::add(V::to_float(V::andi(px, mask)), off), f);
    g = V::mul(V::add(V::to_float(V::andi(V::srl(px, 8), mask)), off), f);
    b = V::mul(V::add(V::to_float(V::andi(V::srl(px, 16), mask)), off), f);
    if (d.scaled) {
      r = V::mul(r, V::set(d.scale[0]));
      g = V::mul(g, V::set(d.scale[1]));
      b = V::mul(b, V::set(d.scale[2]));
    }
  }

  // JFIF Y, Cb, Cr from 8-bit codes exactly as libjpeg's fixed point computes them
  // (SCALEBITS 16): every product and sum is an integer below 2^24, so float is exact.
  static I luma(I r, I g, I b) {
    const F y = V::add(V::add(V::add(V::mul(V::set(19595.0f), V::to_float(r)), V::mul(V::set(38470.0f), V::to_float(g))),
                              V::mul(V::set(7471.0f), V::to_float(b))),
                       V::set(32768.0f));
    return V::trunc(V::mul(y, V::set(1.0f / 65536.0f)));
  }
  static I chroma(I a, I b, I c, float ka, float kb, float kc) {  // ka*a + kb*b + kc*c + 128
    const F s = V::add(V::add(V::add(V::mul(V::set(ka), V::to_float(a)), V::mul(V::set(kb), V::to_float(b))),
                              V::mul(V::set(kc), V::to_float(c))),
                       V::set(8388608.0f + 32767.0f));
    return V::trunc(V::mul(s, V::set(1.0f / 65536.0f)));
  }
};

constexpr int kToneChunk = 256;  // pixels a chunk (row_to_ycc's packed buffer)

// Codes for pixels [0, n) of a row into packed RGBX words, `load(i, r, g, b)` giving the
// linear input of the group at pixel i; the remainder on the scalar lanes.
template <class V, class M, class Load, class LoadOne>
void codes_body(uint32_t* out, int n, const ToneKernelParams& p, Load load, LoadOne load_one) {
  using B = ToneBody<V, M>;
  const uint32_t* lut = srgb8_lut();
  int i = 0;
  for (; i + V::width <= n; i += V::width) {
    typename V::F r, g, b;
    load(i, r, g, b);
    B::curve(r, g, b, p);
    if (p.add) B::add_row(p.add + 3 * size_t(i), r, g, b);
    const auto qr = B::encode(r, p, lut), qg = B::encode(g, p, lut), qb = B::encode(b, p, lut);
    V::store_u32(reinterpret_cast<uint8_t*>(out + i), B::pack_rgbx(qr, qg, qb));
  }
  if constexpr (V::width > 1) {
    if (i < n) {
      auto shifted = [&, i](int j, float& r, float& g, float& b) { load_one(i + j, r, g, b); };
      ToneKernelParams rest = p;
      if (rest.add) rest.add += 3 * size_t(i);
      codes_body<ScalarLanes, M>(out + i, n - i, rest, shifted, shifted);
    }
  } else {
    (void)load_one;
  }
}

template <class V>
void float_to_rgbx_body(const float* rgb, uint8_t* out, int count, const ToneKernelParams& params) {
  const ToneKernelParams p = params;  // a local: byte stores cannot alias it, so it stays in registers
  with_tone_mode(p, [&](auto mode) {
    codes_body<V, decltype(mode)>(
        reinterpret_cast<uint32_t*>(out), count, p,
        [&](int i, typename V::F& r, typename V::F& g, typename V::F& b) { V::load_rgb(rgb + 3 * size_t(i), r, g, b); },
        [&](int i, float& r, float& g, float& b) {
          r = rgb[3 * size_t(i)];
          g = rgb[3 * size_t(i) + 1];
          b = rgb[3 * size_t(i) + 2];
        });
  });
}

template <class V>
void rgbe_to_rgbx_body(const uint8_t* rgbe, uint8_t* out, int count, const ToneKernelParams& params,
                       const RgbeToFloatParams& decode) {
  const ToneKernelParams p = params;
  const RgbeToFloatParams d = decode;
  with_tone_mode(p, [&](auto mode) {
    codes_body<V, decltype(mode)>(
        reinterpret_cast<uint32_t*>(out), count, p,
        [&](int i, typename V::F& r, typename V::F& g, typename V::F& b) {
          ToneBody<V>::decode_rgbe(V::load_rgbe(rgbe + 4 * size_t(i)), r, g, b, d);
        },
        [&](int i, float& r, float& g, float& b) {
          ToneBody<ScalarLanes>::decode_rgbe(ScalarLanes::load_rgbe(rgbe + 4 * size_t(i)), r, g, b, d);
        });
  });
}

// One row: Y codes into y, per-pixel Cb and Cr into cb, cr; the sRGB codes go through a
// chunk of packed words first, then the colour conversion.
template <class V>
void row_to_ycc(const float* rgb, uint8_t* y, int32_t* cb, int32_t* cr, int count,
                const ToneKernelParams& params) {
  using B = ToneBody<V>;
  const ToneKernelParams p = params;
  alignas(32) uint32_t packed[kToneChunk];
  for (int start = 0; start < count; start += kToneChunk) {
    const int n = std::min(count - start, kToneChunk);
    ToneKernelParams chunk = p;
    if (chunk.add) chunk.add += 3 * size_t(start);
    float_to_rgbx_body<V>(rgb + 3 * size_t(start), reinterpret_cast<uint8_t*>(packed), n, chunk);
    int i = 0;
    for (; i + V::width <= n; i += V::width) {
      const typename V::I w = V::load_i(reinterpret_cast<const int32_t*>(packed + i));
      const typename V::I mask = V::seti(0xff);
      const typename V::I R = V::andi(w, mask), G = V::andi(V::srl(w, 8), mask), Bc = V::andi(V::srl(w, 16), mask);
      V::store_u8(y + start + i, B::luma(R, G, Bc));
      V::store_i(cb + start + i, B::chroma(R, G, Bc, -11059.0f, -21709.0f, 32768.0f));
      V::store_i(cr + start + i, B::chroma(R, G, Bc, 32768.0f, -27439.0f, -5329.0f));
    }
    using S = ToneBody<ScalarLanes>;
    for (; i < n; ++i) {
      const int32_t w = int32_t(packed[i]);
      const int32_t R = w & 0xff, G = (w >> 8) & 0xff, Bc = (w >> 16) & 0xff;
      y[start + i] = uint8_t(S::luma(R, G, Bc));
      cb[start + i] = S::chroma(R, G, Bc, -11059.0f, -21709.0f, 32768.0f);
      cr[start + i] = S::chroma(R, G, Bc, 32768.0f, -27439.0f, -5329.0f);
    }
  }
}

// libjpeg's h2v2_downsample, the right edge replicated to an even width.
inline void downsample_2x2(const int32_t* a0, const int32_t* a1, uint8_t* out, int count) {
  const int pairs = count / 2;  // whole 2x2 blocks: a plain loop the compiler vectorises
  for (int c = 0; c < pairs; ++c)
    out[c] = uint8_t((a0[2 * c] + a0[2 * c + 1] + a1[2 * c] + a1[2 * c + 1] + 1 + (c & 1)) >> 2);
  if (count & 1) {  // an odd width: the last column stands for two
    const int c = pairs, x = count - 1;
    out[c] = uint8_t((2 * a0[x] + 2 * a1[x] + 1 + (c & 1)) >> 2);
  }
}

template <class V>
void float_to_yuv420_body(const float* row0, const float* row1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                          uint8_t* v, int count, const ToneKernelParams& p, int32_t* scratch) {
  int32_t* cb0 = scratch;
  int32_t* cr0 = scratch + (count + 1);
  int32_t* cb1 = scratch + 2 * (count + 1);
  int32_t* cr1 = scratch + 3 * (count + 1);
  ToneKernelParams second = p;
  second.add = p.add_second_row;
  row_to_ycc<V>(row0, y0, cb0, cr0, count, p);
  row_to_ycc<V>(row1, y1, cb1, cr1, count, second);
  downsample_2x2(cb0, cb1, u, count);
  downsample_2x2(cr0, cr1, v, count);
}

}  // namespace
}  // namespace hdrcast
