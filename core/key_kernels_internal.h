// Shared by the key kernel files only: the per-value specification every kernel follows.
#pragma once

#include <cfloat>
#include <cstdint>
#include <cstring>

#include "key_kernels.h"

namespace hdrcast {

// Coefficients of log2(m) = (2 / ln 2) * atanh(t) = sum c_k t^k, t = (m - 1) / (m + 1),
// c_k = 2 / (k ln 2) (the odd series of atanh; |t| <= 3 - 2 sqrt 2 after range reduction).
constexpr float kLog2C1 = 2.8853900817779268f;
constexpr float kLog2C3 = 0.9617966939259756f;
constexpr float kLog2C5 = 0.5770780163555854f;
constexpr float kLog2C7 = 0.4121985831111324f;
constexpr float kLog2C9 = 0.3205988979753252f;
constexpr float kSqrt2 = 1.41421356237309505f;

// log2 of a positive, finite, normal float: exponent from the bits, mantissa reduced to
// [sqrt(1/2), sqrt(2)], then the series in t. Every kernel performs these float operations in
// this order, so the value is the same in every kernel.
static inline float log2_spec(float x, bool fast) {
  uint32_t bits;
  std::memcpy(&bits, &x, 4);
  int e = int(bits >> 23) - 127;
  const uint32_t mbits = (bits & 0x007fffffu) | 0x3f800000u;
  float m;
  std::memcpy(&m, &mbits, 4);
  if (m > kSqrt2) {
    m = m * 0.5f;
    e += 1;
  }
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  const float poly = fast ? kLog2C1 + t2 * kLog2C3
                          : kLog2C1 + t2 * (kLog2C3 + t2 * (kLog2C5 + t2 * (kLog2C7 + t2 * kLog2C9)));
  return float(e) + t * poly;
}

// L sanitised as the kernels do: NaN and negatives to 0, +Inf to FLT_MAX.
static inline float clean_luminance(float l) {
  l = l > 0.0f ? l : 0.0f;
  return l < FLT_MAX ? l : FLT_MAX;
}

static inline float log2_luminance_spec(const float* px, const KeyLumParams& p) {
  const float l = p.weights[0] * px[0] + p.weights[1] * px[1] + p.weights[2] * px[2];
  return log2_spec(clean_luminance(l) + p.delta, p.fast);
}

// Exponent bytes below this are taken as this one: 2^(136 - E) must stay a normal float,
// and such pixels are at most 2^-119, far below any delta.
constexpr int kKeyMinExponentByte = 9;

static inline float log2_rgbe_spec(const uint8_t* px, const KeyRgbeParams& p) {
  const int e = px[3] < kKeyMinExponentByte ? kKeyMinExponentByte : px[3];
  const float lm = px[3] == 0 ? 0.0f
                              : p.weights[0] * (float(px[0]) + p.mantissa_offset) +
                                    p.weights[1] * (float(px[1]) + p.mantissa_offset) +
                                    p.weights[2] * (float(px[2]) + p.mantissa_offset);
  // log2(L + delta) = log2(lm + delta * 2^(136 - E)) + (E - 136), with 2^(136-E) exact.
  uint32_t sbits = uint32_t(136 - e + 127) << 23;
  float scale;
  std::memcpy(&scale, &sbits, 4);
  return log2_spec(lm + p.delta * scale, false) + float(e - 136);
}

namespace key_sse2 {
const KeyKernels& kernels();
}
namespace key_avx2 {
const KeyKernels& kernels();
}

}  // namespace hdrcast
