// Reference implementation of the image key.
#include "image_key.h"

#include <cmath>

namespace hdrcast {

double reference_key(const FloatImage& image, double delta) {
  const size_t n = image.pixel_count();
  if (n == 0) return delta;
  double sum = 0;  // a double sum of up to 2^28 terms of |log| < 100 keeps ~1e-6 relative
  for (size_t i = 0; i < n; ++i) {
    const float* p = &image.rgb[3 * i];
    double l = kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]);
    if (!(l > 0) || !std::isfinite(l)) l = 0;
    sum += std::log(delta + l);
  }
  return std::exp(sum / double(n));
}

double max_luminance(const FloatImage& image) {
  double best = 0;
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    const float* p = &image.rgb[3 * i];
    const double l = kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]);
    if (std::isfinite(l) && l > best) best = l;
  }
  return best;
}

}  // namespace hdrcast
