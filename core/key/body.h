// The image-key body, written once over a lane type (simd/lanes_*.h). Included by the key
// kernel files only (one per instruction set); everything here is in the ISA's namespace
// (simd/isa_namespace.h).
#pragma once

#include <bit>
#include <cfloat>
#include <cstdint>

#include "key/kernels.h"
#include "simd/isa_namespace.h"
#include "simd/lane_byte.h"
#include "simd/lanes_scalar.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

#define HDRCAST_KEY_INLINE __attribute__((always_inline)) inline
#define HDRCAST_KEY_INLINE_LAMBDA __attribute__((always_inline))

// log2(m) = (2 / ln 2) atanh(t) = sum c_k t^k, t = (m - 1) / (m + 1), c_k = 2 / (k ln 2): the
// odd series of atanh, |t| <= 3 - 2 sqrt 2 after reduction of m to [sqrt(1/2), sqrt(2)].
constexpr float kLog2C1 = 2.8853900817779268f;
constexpr float kLog2C3 = 0.9617966939259756f;
constexpr float kLog2C5 = 0.5770780163555854f;
constexpr float kLog2C7 = 0.4121985831111324f;
constexpr float kLog2C9 = 0.3205988979753252f;
constexpr float kSqrt2 = 1.41421356237309505f;
// The bits of the float after sqrt(1/2) = kSqrt2 / 2: reduced mantissas lie in [this, kSqrt2].
constexpr int32_t kReducedMantissaFirstBits = 0x3f3504f4;
static_assert(std::bit_cast<int32_t>(kSqrt2 * 0.5f) + 1 == kReducedMantissaFirstBits);
// Exponent bytes below this are taken as this one: 2^(136 - E) must stay a normal float, and
// such pixels are at most 2^-119, far below any delta.
constexpr int kKeyMinExponentByte = 9;

// The sums take the samples of a row in blocks of kKeyBlock. In a block, the samples g, g + 16,
// ..., g + 112 (g < 16) are a group: their log2 values are summed as one log2 of the product
// of their mantissas plus their exponents (KeyBody::group_log2), one series and one division
// for eight samples. Every lane width divides kKeyGroupStride, and a lane takes the same place
// in every vector of a block, so each kernel forms the same groups and multiplies them in the
// same order: the same sums, bit for bit. Each product is rounded seven times, 2^-24 each at
// most: 6.0e-7 on the group's log2, 7.5e-8 a sample, against the series' 2e-7 a sample. The
// samples after the last whole block take one log2 each.
constexpr int kKeyGroupSize = 8, kKeyGroupStride = 16, kKeyBlock = kKeyGroupSize * kKeyGroupStride;
// The bias of a split float's exponent field, and of a split RGBE sample's (the field plus the
// RGBE exponent byte, whose own bias is 136).
constexpr int kSplitFloatBias = 127, kSplitRgbeBias = kSplitFloatBias + 136;

template <class V, bool Fast>
struct KeyBody {
  using F = typename V::F;
  using I = typename V::I;

  // log2(x) as a whole number and a fraction: log2 = whole + frac, |frac| <= 1/2 (with
  // `Units`, frac in units of 2^-24, as Log2Sum adds it).
  struct Parts {
    I whole;
    F frac;
  };

  // log2 of positive, finite, normal x = m 2^e, m in (sqrt(1/2), sqrt(2)]: exponent and
  // mantissa in one integer step, then the series. Subtracting the bits of the smallest
  // reduced mantissa (the float after sqrt(1/2)) puts e in the top bits (an arithmetic
  // shift: e may be negative) and m's offset from it in the low 23; it is the same m and e
  // as taking m in [1, 2) and halving it above sqrt(2), in four integer operations.
  // `Units`: the series' coefficients times 2^24, so frac comes in units of 2^-24 without a
  // multiplication of its own. Scaling by a power of two is exact at every step (no value
  // here comes near overflow or the subnormals), so it is the same number as frac * 2^24.
  template <bool Units = false>
  static Parts log2_parts(F x) {
    const I lowest = V::seti(kReducedMantissaFirstBits);
    const I shifted = V::subi(V::bits(x), lowest);
    const I e = V::sra(shifted, 23);
    const F m = V::from_bits(V::addi(V::andi(shifted, V::seti(0x007fffff)), lowest));
    const F one = V::set(1.0f);
    const F t = V::div(V::sub(m, one), V::add(m, one));
    const F t2 = V::mul(t, t);
    constexpr float u = Units ? 0x1p24f : 1.0f;
    F poly;
    if constexpr (Fast) {
      poly = V::add(V::set(kLog2C1 * u), V::mul(t2, V::set(kLog2C3 * u)));
    } else {
      poly = V::add(V::set(kLog2C7 * u), V::mul(t2, V::set(kLog2C9 * u)));
      poly = V::add(V::set(kLog2C5 * u), V::mul(t2, poly));
      poly = V::add(V::set(kLog2C3 * u), V::mul(t2, poly));
      poly = V::add(V::set(kLog2C1 * u), V::mul(t2, poly));
    }
    return {e, V::mul(t, poly)};
  }
  static F value(const Parts& q) { return V::add(V::to_float(q.whole), q.frac); }
  static F log2(F x) { return value(log2_parts(x)); }

  // log2(delta + L), NaN and negative L as 0, +Inf as FLT_MAX. No clamp is needed for +Inf:
  // log2 above reads its bits as 2^128 exactly, and log2(FLT_MAX) rounds to 128 as well.
  template <bool Units = false>
  static Parts log2_luminance_parts(F r, F g, F b, const KeyLumParams& p) {
    return log2_parts<Units>(luminance_x(r, g, b, p));
  }
  // delta + L, the value whose log2 is taken.
  static F luminance_x(F r, F g, F b, const KeyLumParams& p) {
    F l = V::add(V::add(V::mul(V::set(p.weights[0]), r), V::mul(V::set(p.weights[1]), g)),
                 V::mul(V::set(p.weights[2]), b));
    l = V::max(l, V::set(0.0f));  // maxps: the second operand (0) when l is NaN
    return V::add(l, V::set(p.delta));
  }
  static F log2_luminance(F r, F g, F b, const KeyLumParams& p) {
    return value(log2_luminance_parts(r, g, b, p));
  }

  // log2(L + delta) = log2(lm + delta 2^(136 - E)) + (E - 136), 2^(136 - E) exact; E = 0 black.
  // The fraction in units of 2^-24 (for Log2Sum).
  static Parts log2_rgbe(I px, const KeyRgbeParams& p) {
    I e;
    const F x = rgbe_x(px, p, e);
    const Parts q = KeyBody<V, false>::template log2_parts<true>(x);
    return {V::addi(q.whole, V::subi(e, V::seti(136))), q.frac};
  }
  // lm + delta 2^(136 - E), with E (raised to kKeyMinExponentByte) in `e`.
  static F rgbe_x(I px, const KeyRgbeParams& p, I& e) {
    const I e_raw = V::srl(px, 24);
    e = V::maxi(e_raw, V::seti(kKeyMinExponentByte));
    // w.(m + offset) as w.m + offset (w0 + w1 + w2): one add where there were three.
    const float weighted_offset = p.mantissa_offset * (p.weights[0] + p.weights[1] + p.weights[2]);
    const F mr = V::to_float(byte_of_lanes<V>(px, 0));
    const F mg = V::to_float(byte_of_lanes<V>(px, 1));
    const F mb = V::to_float(byte_of_lanes<V>(px, 2));
    F lm = V::add(V::add(V::add(V::mul(V::set(p.weights[0]), mr), V::mul(V::set(p.weights[1]), mg)),
                         V::mul(V::set(p.weights[2]), mb)),
                  V::set(weighted_offset));
    lm = V::select(V::eqi(e_raw, V::seti(0)), V::set(0.0f), lm);
    const F scale = V::from_bits(V::sll(V::subi(V::seti(263), e), 23));
    return V::add(lm, V::mul(V::set(p.delta), scale));
  }

  // x = mantissa 2^(exponent - kSplitFloatBias), the mantissa in [1, 2): the float's own
  // fields, for positive, finite, normal x (+Inf reads as 2^128, as log2_parts reads it). Read
  // from the bits on every lane type, not by V::mantissa: AVX-512's getmant normalises a
  // subnormal (delta 0), and the kernels would then part from the scalar sums.
  struct Split {
    I exponent;
    F mantissa;
  };
  static Split split(F x) {
    const I bits = V::bits(x);
    return {V::srl(bits, 23),
            V::from_bits(V::ori(V::andi(bits, V::seti(0x007fffff)), V::seti(0x3f800000)))};
  }
  // The x of log2_rgbe split, the RGBE exponent byte added to the exponent (kSplitRgbeBias).
  static Split split_rgbe(I px, const KeyRgbeParams& p) {
    I e;
    Split s = split(rgbe_x(px, p, e));
    s.exponent = V::addi(s.exponent, e);
    return s;
  }

  // The log2 sum of a group of kKeyGroupSize samples from their split values: one log2 of the
  // product of their mantissas (in [1, 256)), in a fixed tree, plus their exponents, less
  // `bias` each. The fraction in units of 2^-24.
  static Parts group_log2(const Split (&s)[kKeyGroupSize], int bias) {
    const auto m = [&](int a, int b) { return V::mul(s[a].mantissa, s[b].mantissa); };
    const auto e = [&](int a, int b) { return V::addi(s[a].exponent, s[b].exponent); };
    const F product = V::mul(V::mul(m(0, 1), m(2, 3)), V::mul(m(4, 5), m(6, 7)));
    const I exponents = V::addi(V::addi(e(0, 1), e(2, 3)), V::addi(e(4, 5), e(6, 7)));
    const Parts q = log2_parts<true>(product);
    return {V::addi(q.whole, V::subi(exponents, V::seti(kKeyGroupSize * bias))), q.frac};
  }
};

// Sums of log2 values in fixed point: the whole parts as integers and the fractions in units
// of 2^-24 (each rounded to nearest: at most 2^-25 off, below the series' own error), in int32
// lanes moved to int64 totals every kFlushEvery groups, before they could overflow (|frac|
// <= 2^23 units, |whole| <= 300). Integer sums do not depend on their order, so every kernel,
// lane width, step and row split gives the same total, bit for bit.
template <class V>
struct Log2Sum {
  static constexpr int kFlushEvery = 64;
  using I = typename V::I;
  I whole = V::seti(0), frac = V::seti(0);
  int pending = 0;
  int64_t whole_total = 0, frac_total = 0;

  // Parts with the fraction in units of 2^-24 (log2_parts<true>).
  template <class Parts>
  HDRCAST_KEY_INLINE void add(const Parts& q) {
    whole = V::addi(whole, q.whole);
    frac = V::addi(frac, V::round_to_int(q.frac));
    if (++pending == kFlushEvery) flush();
  }
  void flush() {
    int32_t w[V::width], f[V::width];
    V::store_i(w, whole);
    V::store_i(f, frac);
    for (int k = 0; k < V::width; ++k) {
      whole_total += w[k];
      frac_total += f[k];
    }
    whole = V::seti(0);
    frac = V::seti(0);
    pending = 0;
  }
};

// The double total of fixed-point sums (exact while the frame has fewer than 2^29 pixels).
template <class... Sums>
double log2_total(Sums&... sums) {
  int64_t whole = 0, frac = 0;
  ((sums.flush(), whole += sums.whole_total, frac += sums.frac_total), ...);
  return double(whole) + double(frac) * 0x1p-24;
}

// Three planes of V::width pixels whose lanes may be in any pixel order (a sum does not
// care): the lane type's cheaper unordered split where it has one.
template <class V>
HDRCAST_KEY_INLINE void load_rgb_for_sum(const float* p, typename V::F& r, typename V::F& g,
                                         typename V::F& b) {
  if constexpr (requires { V::load_rgb_unordered(p, r, g, b); }) {
    V::load_rgb_unordered(p, r, g, b);
  } else {
    V::load_rgb(p, r, g, b);
  }
}

// Adds the groups of `blocks` whole blocks of samples (kKeyBlock) to `sum`; split_at(i) gives
// the split values of samples i .. i + V::width - 1, less `bias` each in the exponent.
template <class V, bool Fast, class SplitAt>
HDRCAST_KEY_INLINE void add_blocks(int blocks, int bias, SplitAt split_at, Log2Sum<V>& sum) {
  using B = KeyBody<V, Fast>;
  for (int block = 0; block < blocks; ++block)
    for (int g = 0; g < kKeyGroupStride; g += V::width) {
      const int first = block * kKeyBlock + g;
      typename B::Split s[kKeyGroupSize];
      for (int k = 0; k < kKeyGroupSize; ++k) s[k] = split_at(first + k * kKeyGroupStride);
      sum.add(B::group_log2(s, bias));
    }
}

template <class V, bool Fast>
double sum_log2_float_body(const float* rgb, int count, int step, const KeyLumParams& p) {
  using B = KeyBody<V, Fast>;
  Log2Sum<V> sum;
  Log2Sum<ScalarLanes> rest;
  const int blocks = count / kKeyBlock;
  const auto pixels = [rgb, step](int i) { return rgb + 3 * size_t(i) * size_t(step); };
  if (step == 1) {
    add_blocks<V, Fast>(
        blocks, kSplitFloatBias,
        [&](int i) HDRCAST_KEY_INLINE_LAMBDA {
          typename V::F r, g, b;
          load_rgb_for_sum<V>(pixels(i), r, g, b);
          return B::split(B::luminance_x(r, g, b, p));
        },
        sum);
  } else {
    add_blocks<V, Fast>(
        blocks, kSplitFloatBias,
        [&](int i) HDRCAST_KEY_INLINE_LAMBDA {
          typename V::F r, g, b;
          V::load_rgb_strided(pixels(i), step, r, g, b);
          return B::split(B::luminance_x(r, g, b, p));
        },
        sum);
  }
  int i = blocks * kKeyBlock;
  for (; i + V::width <= count; i += V::width) {  // after the blocks, one log2 a sample
    typename V::F r, g, b;
    if (step == 1) {
      V::load_rgb(pixels(i), r, g, b);
    } else {
      V::load_rgb_strided(pixels(i), step, r, g, b);
    }
    sum.add(B::template log2_luminance_parts<true>(r, g, b, p));
  }
  for (; i < count; ++i) {  // the remainder on the scalar lanes
    const float* px = pixels(i);
    rest.add(
        KeyBody<ScalarLanes, Fast>::template log2_luminance_parts<true>(px[0], px[1], px[2], p));
  }
  return log2_total(sum, rest);
}

template <class V>
double sum_log2_float_of(const float* rgb, int count, int step, const KeyLumParams& p) {
  return p.fast ? sum_log2_float_body<V, true>(rgb, count, step, p)
                : sum_log2_float_body<V, false>(rgb, count, step, p);
}

template <class V, bool Fast>
void log2_float_body(const float* rgb, int count, const KeyLumParams& p, float* out) {
  int i = 0;
  for (; i + V::width <= count; i += V::width) {
    typename V::F r, g, b;
    V::load_rgb(rgb + 3 * size_t(i), r, g, b);
    V::store_f(out + i, KeyBody<V, Fast>::log2_luminance(r, g, b, p));
  }
  for (; i < count; ++i) {
    const float* px = rgb + 3 * size_t(i);
    out[i] = KeyBody<ScalarLanes, Fast>::log2_luminance(px[0], px[1], px[2], p);
  }
}

template <class V>
void log2_float_of(const float* rgb, int count, const KeyLumParams& p, float* out) {
  if (p.fast) {
    log2_float_body<V, true>(rgb, count, p, out);
  } else {
    log2_float_body<V, false>(rgb, count, p, out);
  }
}

template <class V>
double sum_log2_rgbe_of(const uint8_t* rgbe, int count, int step, const KeyRgbeParams& p) {
  using B = KeyBody<V, false>;
  Log2Sum<V> sum;
  Log2Sum<ScalarLanes> rest;
  const auto pixels = [rgbe, step](int i) { return rgbe + 4 * size_t(i) * size_t(step); };
  const auto split_of = [&](typename V::I px)
                            HDRCAST_KEY_INLINE_LAMBDA { return B::split_rgbe(px, p); };
  const int blocks = count / kKeyBlock;
  if (step == 1) {
    add_blocks<V, false>(
        blocks, kSplitRgbeBias,
        [&](int i) HDRCAST_KEY_INLINE_LAMBDA { return split_of(V::load_rgbe(pixels(i))); }, sum);
  } else {
    // Every second pixel: two full loads and one in-register shuffle, where the lanes have
    // it. The loads reach one pixel past the last one sampled, so the last block, when it
    // ends the row, loads its samples one by one.
    int paired = 0;
    if constexpr (requires { V::load_rgbe_even(rgbe); }) {
      if (step == 2) {
        paired = blocks * kKeyBlock < count ? blocks : blocks - (blocks > 0);
        add_blocks<V, false>(
            paired, kSplitRgbeBias,
            [&](int i) HDRCAST_KEY_INLINE_LAMBDA { return split_of(V::load_rgbe_even(pixels(i))); },
            sum);
      }
    }
    const uint8_t* from = pixels(paired * kKeyBlock);
    add_blocks<V, false>(
        blocks - paired, kSplitRgbeBias,
        [&](int i) HDRCAST_KEY_INLINE_LAMBDA {
          return split_of(V::load_rgbe_strided(from + 4 * size_t(i) * size_t(step), step));
        },
        sum);
  }
  int i = blocks * kKeyBlock;
  for (; i + V::width <= count; i += V::width)  // after the blocks, one log2 a sample
    sum.add(B::log2_rgbe(
        step == 1 ? V::load_rgbe(pixels(i)) : V::load_rgbe_strided(pixels(i), step), p));
  for (; i < count; ++i)
    rest.add(KeyBody<ScalarLanes, false>::log2_rgbe(ScalarLanes::load_rgbe(pixels(i)), p));
  return log2_total(sum, rest);
}

template <class V>
KeyKernels key_kernels_of(KernelIsa isa) {
  return KeyKernels{isa, sum_log2_float_of<V>, sum_log2_rgbe_of<V>, log2_float_of<V>};
}

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
