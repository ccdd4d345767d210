// One double "lane": the shading layer's reference instance (shading.h), the same shader
// evaluated in double precision with exact library math. For reference code only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "simd/isa_namespace.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

struct DoubleLanes {
  static constexpr int width = 1;
  static constexpr bool reference = true;
  using F = double;
  using I = int32_t;
  using M = bool;

  template <class T>
  static F set(T v) {
    return double(v);
  }  // float constants too, widened on purpose
  static I seti(int32_t v) { return v; }
  static F add(F a, F b) { return a + b; }
  static F sub(F a, F b) { return a - b; }
  static F mul(F a, F b) { return a * b; }
  static F div(F a, F b) { return a / b; }
  static F min(F a, F b) { return a < b ? a : b; }
  static F max(F a, F b) { return a > b ? a : b; }
  static F sqrt(F a) { return std::sqrt(a); }
  static F abs(F a) { return std::fabs(a); }
  static M lt(F a, F b) { return a < b; }
  static M le(F a, F b) { return a <= b; }
  static M gt(F a, F b) { return a > b; }
  static M ge(F a, F b) { return a >= b; }
  static M and_m(M a, M b) { return a && b; }
  static M or_m(M a, M b) { return a || b; }
  static M andnot_m(M a, M b) { return !a && b; }
  static bool any(M m) { return m; }
  static F select(M m, F a, F b) { return m ? a : b; }
  static I select_i(M m, I a, I b) { return m ? a : b; }
  static F to_float(I a) { return double(a); }
  static I trunc(F a) { return I(a); }
  static I addi(I a, I b) { return a + b; }
  static I sll(I a, int n) { return I(uint32_t(a) << n); }
  static I srl(I a, int n) { return I(uint32_t(a) >> n); }
  static I andi(I a, I b) { return a & b; }
  static F lane_offsets() { return 0.0; }
  static I gather_i(const int32_t* base, I index) { return base[index]; }
  static F gather_f(const float* base, I index) { return double(base[index]); }
  static void store_rgb(double* p, F r, F g, F b) {
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
};

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
