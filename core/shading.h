// A small HLSL-like shading layer over a lane type (lanes_*.h): float, float2, float3, float4,
// dot, normalize, reflect, lerp, saturate, exp2, so a pixel shader reads like its HLSL and
// compiles for one lane (the specification), 4 (SSE2) and 8 (AVX2) lanes, and for double
// (lanes_double.h, the reference). For kernel files only: everything has internal linkage.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace hdrcast {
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
    requires std::is_arithmetic_v<T>
  Float(T c) : v(V::set(c)) {}
};

template <class V> Float<V> operator+(Float<V> a, Float<V> b) { return {V::add(a.v, b.v)}; }
template <class V> Float<V> operator-(Float<V> a, Float<V> b) { return {V::sub(a.v, b.v)}; }
template <class V> Float<V> operator*(Float<V> a, Float<V> b) { return {V::mul(a.v, b.v)}; }
template <class V> Float<V> operator/(Float<V> a, Float<V> b) { return {V::div(a.v, b.v)}; }
template <class V> Float<V> operator-(Float<V> a) { return {V::sub(V::set(0.0f), a.v)}; }
template <class V> Float<V> operator+(Float<V> a, double b) { return a + Float<V>(b); }
template <class V> Float<V> operator-(Float<V> a, double b) { return a - Float<V>(b); }
template <class V> Float<V> operator*(Float<V> a, double b) { return a * Float<V>(b); }
template <class V> Float<V> operator/(Float<V> a, double b) { return a / Float<V>(b); }
template <class V> Float<V> operator*(double a, Float<V> b) { return Float<V>(a) * b; }
template <class V> Float<V> operator-(double a, Float<V> b) { return Float<V>(a) - b; }
template <class V> Float<V> operator+(double a, Float<V> b) { return Float<V>(a) + b; }

template <class V> Mask<V> operator<(Float<V> a, Float<V> b) { return {V::lt(a.v, b.v)}; }
template <class V> Mask<V> operator<=(Float<V> a, Float<V> b) { return {V::le(a.v, b.v)}; }
template <class V> Mask<V> operator>(Float<V> a, Float<V> b) { return {V::gt(a.v, b.v)}; }
template <class V> Mask<V> operator>=(Float<V> a, Float<V> b) { return {V::ge(a.v, b.v)}; }
template <class V> Mask<V> operator<(Float<V> a, double b) { return a < Float<V>(b); }
template <class V> Mask<V> operator>=(Float<V> a, double b) { return a >= Float<V>(b); }
template <class V> Mask<V> operator>(Float<V> a, double b) { return a > Float<V>(b); }
template <class V> Mask<V> operator&&(Mask<V> a, Mask<V> b) { return {V::and_m(a.m, b.m)}; }
template <class V> Mask<V> operator||(Mask<V> a, Mask<V> b) { return {V::or_m(a.m, b.m)}; }
template <class V> Mask<V> and_not(Mask<V> a, Mask<V> b) { return {V::andnot_m(a.m, b.m)}; }  // !a && b
template <class V> bool any(Mask<V> a) { return V::any(a.m); }

template <class V> Float<V> select(Mask<V> m, Float<V> a, Float<V> b) { return {V::select(m.m, a.v, b.v)}; }
template <class V> Int<V> select(Mask<V> m, Int<V> a, Int<V> b) { return {V::select_i(m.m, a.v, b.v)}; }
template <class V> Float<V> min(Float<V> a, Float<V> b) { return {V::min(a.v, b.v)}; }
template <class V> Float<V> max(Float<V> a, Float<V> b) { return {V::max(a.v, b.v)}; }
template <class V> Float<V> sqrt(Float<V> a) { return {V::sqrt(a.v)}; }
template <class V> Float<V> abs(Float<V> a) { return {V::abs(a.v)}; }
// NaN goes to 0, as minps / maxps give the second operand.
template <class V> Float<V> saturate(Float<V> a) { return {V::min(V::max(a.v, V::set(0.0f)), V::set(1.0f))}; }
template <class V> Float<V> lerp(Float<V> a, Float<V> b, Float<V> t) { return a + (b - a) * t; }
// Toward zero, for values inside the int range.
template <class V> Int<V> to_int(Float<V> a) { return {V::trunc(a.v)}; }
template <class V> Float<V> to_float(Int<V> a) { return {V::to_float(a.v)}; }
template <class V> Float<V> floor(Float<V> a) {
  const Float<V> t = to_float(to_int(a));
  return select(t > a, t - 1.0, t);
}

// 2^x; below 2^-126 it is 0, as a shader flushes denormals. Float lanes: 2^round(x) from
// the exponent bits times a degree-6 series for 2^f, f in [-1/2, 1/2] (relative error
// below 3e-7; exactly 1 at f = 0, so integer x is exact). Double lanes: std::exp2.
template <class V>
Float<V> exp2(Float<V> x) {
  if constexpr (V::reference) {
    return {x.v < -126 ? 0.0 : std::exp2(std::min(x.v, 127.0))};
  } else {
    const Float<V> c = min(x, Float<V>(127.0f));
    const Float<V> n = floor(c + 0.5);
    const Float<V> f = c - n;
    const Float<V> p =
        1.0 + f * (0.693147182 + f * (0.240226507 + f * (0.0555041087 + f * (0.00961812911 + f * (0.00133335581 + f * 0.000154034424)))));
    const Float<V> scale{V::from_bits(V::sll(V::addi(to_int(max(n, Float<V>(-126.0f))).v, V::seti(127)), 23))};
    return select(x < -126.0, Float<V>(0.0f), p * scale);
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
    requires std::is_arithmetic_v<T>
  float3(const T* p) : x(p[0]), y(p[1]), z(p[2]) {}  // a uniform from three numbers
};

template <class V>
struct float4 {
  Float<V> x, y, z, w;
  float3<V> xyz() const { return {x, y, z}; }
};

template <class V> float3<V> operator+(const float3<V>& a, const float3<V>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class V> float3<V> operator-(const float3<V>& a, const float3<V>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class V> float3<V> operator*(const float3<V>& a, const float3<V>& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <class V> float3<V> operator*(const float3<V>& a, Float<V> s) { return {a.x * s, a.y * s, a.z * s}; }
template <class V> float3<V> operator*(Float<V> s, const float3<V>& a) { return a * s; }
template <class V> Float<V> dot(const float3<V>& a, const float3<V>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class V> float3<V> normalize(const float3<V>& a) { return a * (Float<V>(1.0f) / sqrt(dot(a, a))); }
// HLSL reflect: i - 2 dot(n, i) n, for incident i and unit normal n.
template <class V> float3<V> reflect(const float3<V>& i, const float3<V>& n) { return i - n * (2.0 * dot(n, i)); }
template <class V> float3<V> lerp(const float3<V>& a, const float3<V>& b, Float<V> t) {
  return {lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
}
template <class V> float3<V> saturate(const float3<V>& a) { return {saturate(a.x), saturate(a.y), saturate(a.z)}; }
template <class V> float3<V> select(Mask<V> m, const float3<V>& a, const float3<V>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

}  // namespace shading
}  // namespace
}  // namespace hdrcast
