// A small HLSL-like shading layer over a lane type (simd/lanes_*.h): float, float2, float3, float4,
// dot, normalize, reflect, lerp, saturate, exp2, so a pixel shader reads like its HLSL and
// compiles for one lane (the specification), 4 (SSE2) and 8 (AVX2) lanes, and for double
// (simd/lanes_double.h, the reference). For kernel files only: in the ISA's namespace
// (simd/isa_namespace.h).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "simd/isa_namespace.h"

// Every operation is inlined: passed by value through a call, a vector wrapper goes through
// memory, which costs more than the operation.
#define HDRCAST_INLINE inline __attribute__((always_inline))
#define HDRCAST_LAMBDA_INLINE __attribute__((always_inline))

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {
namespace shading {

template <class V>
struct Mask {
  typename V::M m;
};

template <class V>
struct Int {
  typename V::I v;
};

// HLSL's `float`: one value per lane. Numbers convert implicitly, as literals do in HLSL.
template <class V>
struct Float {
  typename V::F v;
  Float() = default;
  Float(typename V::F x) requires(!std::is_arithmetic_v<typename V::F>) : v(x) {}
  template <class T>
  requires std::is_arithmetic_v<T> Float(T c) : v(V::set(c)) {}
};

template <class V>
HDRCAST_INLINE Float<V> operator+(Float<V> a, Float<V> b) {
  return {V::add(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> operator-(Float<V> a, Float<V> b) {
  return {V::sub(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> operator*(Float<V> a, Float<V> b) {
  return {V::mul(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> operator/(Float<V> a, Float<V> b) {
  return {V::div(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> operator+(Float<V> a, double b) {
  return a + Float<V>(b);
}
template <class V>
HDRCAST_INLINE Float<V> operator-(Float<V> a, double b) {
  return a - Float<V>(b);
}
template <class V>
HDRCAST_INLINE Float<V> operator*(Float<V> a, double b) {
  return a * Float<V>(b);
}
template <class V>
HDRCAST_INLINE Float<V> operator/(Float<V> a, double b) {
  return a / Float<V>(b);
}
template <class V>
HDRCAST_INLINE Float<V> operator*(double a, Float<V> b) {
  return Float<V>(a) * b;
}
template <class V>
HDRCAST_INLINE Float<V> operator-(double a, Float<V> b) {
  return Float<V>(a) - b;
}
template <class V>
HDRCAST_INLINE Float<V> operator+(double a, Float<V> b) {
  return Float<V>(a) + b;
}

template <class V>
HDRCAST_INLINE Mask<V> operator<(Float<V> a, Float<V> b) {
  return {V::lt(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Mask<V> operator<=(Float<V> a, Float<V> b) {
  return {V::le(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Mask<V> operator>(Float<V> a, Float<V> b) {
  return {V::gt(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Mask<V> operator>=(Float<V> a, Float<V> b) {
  return {V::ge(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Mask<V> operator<(Float<V> a, double b) {
  return a < Float<V>(b);
}
template <class V>
HDRCAST_INLINE Mask<V> operator>=(Float<V> a, double b) {
  return a >= Float<V>(b);
}
template <class V>
HDRCAST_INLINE Mask<V> operator>(Float<V> a, double b) {
  return a > Float<V>(b);
}
template <class V>
HDRCAST_INLINE Mask<V> operator&&(Mask<V> a, Mask<V> b) {
  return {V::and_m(a.m, b.m)};
}
template <class V>
HDRCAST_INLINE Mask<V> operator||(Mask<V> a, Mask<V> b) {
  return {V::or_m(a.m, b.m)};
}
template <class V>
HDRCAST_INLINE Mask<V> and_not(Mask<V> a, Mask<V> b) {
  return {V::andnot_m(a.m, b.m)};
}  // !a && b
template <class V>
HDRCAST_INLINE bool any(Mask<V> a) {
  return V::any(a.m);
}

template <class V>
HDRCAST_INLINE Float<V> select(Mask<V> m, Float<V> a, Float<V> b) {
  return {V::select(m.m, a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Int<V> select(Mask<V> m, Int<V> a, Int<V> b) {
  return {V::select_i(m.m, a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> min(Float<V> a, Float<V> b) {
  return {V::min(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> max(Float<V> a, Float<V> b) {
  return {V::max(a.v, b.v)};
}
template <class V>
HDRCAST_INLINE Float<V> sqrt(Float<V> a) {
  return {V::sqrt(a.v)};
}
template <class V>
HDRCAST_INLINE Float<V> abs(Float<V> a) {
  return {V::abs(a.v)};
}
// The sign bit as a mask; a sign flip (of every lane, or where m is set) that touches the
// sign bit only, as HLSL's unary minus does.
template <class V>
HDRCAST_INLINE Mask<V> sign_bit(Float<V> a) {
  if constexpr (V::reference)
    return {std::signbit(a.v)};
  else
    return {V::lti(V::bits(a.v), V::seti(0))};
}
template <class V>
HDRCAST_INLINE Float<V> negate(Float<V> a) {
  if constexpr (V::reference)
    return {-a.v};
  else
    return {V::from_bits(V::xori(V::bits(a.v), V::seti(int32_t(0x80000000u))))};
}
template <class V>
HDRCAST_INLINE Float<V> operator-(Float<V> a) {
  return negate(a);
}
template <class V>
HDRCAST_INLINE Float<V> flip_if(Mask<V> m, Float<V> a) {
  if constexpr (V::reference)
    return {m.m ? -a.v : a.v};
  else
    return {V::from_bits(
        V::xori(V::bits(a.v), V::andi(V::mask_bits(m.m), V::seti(int32_t(0x80000000u)))))};
}
// NaN goes to 0, as minps / maxps give the second operand.
template <class V>
HDRCAST_INLINE Float<V> saturate(Float<V> a) {
  return {V::min(V::max(a.v, V::set(0.0f)), V::set(1.0f))};
}
template <class V>
HDRCAST_INLINE Float<V> lerp(Float<V> a, Float<V> b, Float<V> t) {
  return a + (b - a) * t;
}
// Toward zero, for values inside the int range.
template <class V>
HDRCAST_INLINE Int<V> to_int(Float<V> a) {
  return {V::trunc(a.v)};
}
template <class V>
HDRCAST_INLINE Float<V> to_float(Int<V> a) {
  return {V::to_float(a.v)};
}
// Toward zero, kept as a float: floor for values >= 0.
template <class V>
HDRCAST_INLINE Float<V> trunc(Float<V> a) {
  return to_float(to_int(a));
}
template <class V>
HDRCAST_INLINE Float<V> floor(Float<V> a) {
  const Float<V> t = to_float(to_int(a));
  return select(t > a, t - 1.0, t);
}

// 2^x; below 2^-126 it is 0, as a shader flushes denormals. Float lanes: 2^n, n = x rounded
// to nearest, from the exponent bits, times a degree-6 series for 2^f, f = x - n in
// [-1/2, 1/2] (relative error below 3e-7). When every lane's x is an integer (f = 0, where
// the series is exactly 1) the series is skipped: the same result, sooner. Double lanes:
// std::exp2.
template <class V>
HDRCAST_INLINE Float<V> exp2(Float<V> x) {
  if constexpr (V::reference) {
    return {x.v < -126 ? 0.0 : std::exp2(std::min(x.v, 127.0))};
  } else {
    const Float<V> c = max(min(x, Float<V>(127.0f)), Float<V>(-127.0f));
    const Int<V> n{V::round_to_int(c.v)};
    const Float<V> f = c - to_float(n);
    const Float<V> scale{V::from_bits(V::sll(V::addi(n.v, V::seti(127)), 23))};
    const Mask<V> flushed = x < -126.0;
    if (!any(f < 0.0 || f > 0.0)) return select(flushed, Float<V>(0.0f), scale);
    const Float<V> p =
        1.0 + f * (0.693147182 +
                   f * (0.240226507 +
                        f * (0.0555041087 +
                             f * (0.00961812911 + f * (0.00133335581 + f * 0.000154034424)))));
    return select(flushed, Float<V>(0.0f), p * scale);
  }
}

template <class V>
struct float2 {
  Float<V> x, y;
};

template <class V>
struct float3 {
  Float<V> x, y, z;
  float3() = default;
  float3(Float<V> a, Float<V> b, Float<V> c) : x(a), y(b), z(c) {}
  template <class T>
  requires std::is_arithmetic_v<T> float3(const T* p)
      : x(p[0]), y(p[1]), z(p[2]) {}  // a uniform from three numbers
};

template <class V>
struct float4 {
  Float<V> x, y, z, w;
  float3<V> xyz() const { return {x, y, z}; }
};

template <class V>
HDRCAST_INLINE float3<V> operator+(const float3<V>& a, const float3<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
HDRCAST_INLINE float3<V> operator-(const float3<V>& a, const float3<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V>
HDRCAST_INLINE float3<V> operator*(const float3<V>& a, const float3<V>& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class V>
HDRCAST_INLINE float3<V> operator*(const float3<V>& a, Float<V> s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class V>
HDRCAST_INLINE float3<V> operator*(Float<V> s, const float3<V>& a) {
  return a * s;
}
template <class V>
HDRCAST_INLINE Float<V> dot(const float3<V>& a, const float3<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class V>
HDRCAST_INLINE float3<V> normalize(const float3<V>& a) {
  return a * (Float<V>(1.0f) / sqrt(dot(a, a)));
}
// HLSL reflect: i - 2 dot(n, i) n, for incident i and unit normal n.
template <class V>
HDRCAST_INLINE float3<V> reflect(const float3<V>& i, const float3<V>& n) {
  return i - n * (2.0 * dot(n, i));
}
template <class V>
HDRCAST_INLINE float3<V> lerp(const float3<V>& a, const float3<V>& b, Float<V> t) {
  return {lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
}
template <class V>
HDRCAST_INLINE float3<V> saturate(const float3<V>& a) {
  return {saturate(a.x), saturate(a.y), saturate(a.z)};
}
template <class V>
HDRCAST_INLINE float3<V> select(Mask<V> m, const float3<V>& a, const float3<V>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

}  // namespace shading
}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
