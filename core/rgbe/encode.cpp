// Implementation of the RGBE pixel encoder.
#include "rgbe/encode.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrcast {
namespace {

double clean(double v) {
  if (!(v > 0)) return 0;  // negative, zero and NaN
  return std::min(v, double(std::numeric_limits<float>::max()));
}

uint8_t mantissa(double c, int e) {
  // ldexp by a power of two is exact, so c < 2^e gives a value below 256 before truncation.
  return uint8_t(std::min(255.0, std::floor(std::ldexp(c, 8 - e))));
}

}  // namespace

void float_to_rgbe(float r, float g, float b, uint8_t out[4]) {
  const double cr = clean(double(r)), cg = clean(double(g)), cb = clean(double(b));
  const double d = std::max({cr, cg, cb});
  if (d <= 1e-32) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  int e = 0;
  std::frexp(d, &e);     // d = f * 2^e, 0.5 <= f < 1
  e = std::min(e, 127);  // E = 255 is the largest exponent; brighter values saturate
  out[0] = mantissa(cr, e);
  out[1] = mantissa(cg, e);
  out[2] = mantissa(cb, e);
  out[3] = uint8_t(e + 128);
}

void encode_rgbe_image(const FloatImage& in, RgbeImage& out, double scale) {
  out.resize(in.width, in.height);
  out.format = PixelFormat::rgbe;
  const float* src = in.rgb.data();
  uint8_t* dst = out.bytes.data();
  const size_t n = in.pixel_count();
  if (scale == 1.0) {
    for (size_t i = 0; i < n; ++i)
      float_to_rgbe(src[3 * i], src[3 * i + 1], src[3 * i + 2], dst + 4 * i);
    return;
  }
  for (size_t i = 0; i < n; ++i)
    float_to_rgbe(float(double(src[3 * i]) * scale), float(double(src[3 * i + 1]) * scale),
                  float(double(src[3 * i + 2]) * scale), dst + 4 * i);
}

}  // namespace hdrcast
