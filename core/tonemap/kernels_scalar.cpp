// Scalar tone-mapping kernels: the lane-templated body on one lane, the specification.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "simd/lanes_scalar.h"
#include "tonemap/body.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast {

namespace {

int srgb8_double(float c) {
  const double x = std::clamp(double(c), 0.0, 1.0);
  const double v = x <= double(kSrgbLinearLimit) ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return int(std::floor(v * 255 + 0.5));
}

// thresholds[k]: the smallest float whose correctly rounded code is k + 1 (k = 0 .. 254),
// found from the inverse curve and then checked float by float against the double curve.
std::array<float, 255> build_thresholds() {
  std::array<float, 255> t{};
  for (int k = 1; k <= 255; ++k) {
    const double v = (k - 0.5) / 255;
    const double x =
        v <= 12.92 * double(kSrgbLinearLimit) ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    float f = float(x);
    while (f > 0 && srgb8_double(std::nextafter(f, 0.0f)) >= k) f = std::nextafter(f, 0.0f);
    while (srgb8_double(f) < k) f = std::nextafter(f, 2.0f);
    t[size_t(k - 1)] = f;
  }
  return t;
}

const std::array<float, 255>& thresholds() {
  static const std::array<float, 255> t = build_thresholds();
  return t;
}

float bits_to_float(uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}

std::vector<uint32_t> build_lut() {
  std::vector<uint32_t> lut(size_t(kSrgbLutBins) + 7, 0);  // padded: whole-vector loads stay inside
  for (int k = 0; k < kSrgbLutBins; ++k) {
    const uint32_t first = kSrgbLutFirstBits + (uint32_t(k) << 15), last = first + 0x7fff;
    const int base = srgb8_exact(bits_to_float(first));
    if (k == 0 && base != 0) std::abort();  // values below the table are code 0 too
    const int top = srgb8_exact(bits_to_float(std::min(last, 0x3f800000u)));
    uint32_t low = 0x8000;
    if (top != base) {  // the first float of the next code lies in this bin
      uint32_t t;
      std::memcpy(&t, &thresholds()[size_t(base)], 4);
      if (top != base + 1 || (t >> 15) != (first >> 15)) std::abort();  // the table's premise
      low = t & 0x7fff;
    }
    lut[size_t(k)] = uint32_t(base + 1) << 16 | low;
  }
  return lut;
}

}  // namespace

int srgb8_exact(float c) {
  if (!(c > 0)) return 0;  // also NaN
  return int(std::upper_bound(thresholds().begin(), thresholds().end(), c) - thresholds().begin());
}

const uint32_t* srgb8_lut() {
  static const std::vector<uint32_t> lut = build_lut();
  return lut.data();
}

namespace tonemap_scalar {
const ToneKernels& kernels() {
  using Scalar = ToneKernelSet<ScalarLanes>;
  static const ToneKernels k{KernelIsa::scalar,       Scalar::float_to_rgbx,  Scalar::rgbe_to_rgbx,
                             Scalar::float_to_yuv420, Scalar::rgbe_to_yuv420, Scalar::encode_srgb8};
  return k;
}
}  // namespace tonemap_scalar

}  // namespace hdrcast
