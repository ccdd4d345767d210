// Environments for the cube map and shader tests: uniform, or a function of direction.
#pragma once

#include <cmath>
#include <cstring>
#include <functional>

#include "envmap/cube_map.h"
#include "rgbe/encode.h"

namespace hdrcast::test {

// Every pixel the same RGBE word.
inline RgbeImage uniform_environment(int w, int h, const uint8_t rgbe[4]) {
  RgbeImage img;
  img.resize(w, h);
  for (size_t i = 0; i < img.pixel_count(); ++i) std::memcpy(img.bytes.data() + 4 * i, rgbe, 4);
  return img;
}

// Each pixel encodes f(direction of its centre), f giving linear RGB.
inline RgbeImage environment_of(int w, int h,
                                const std::function<void(const double d[3], double rgb[3])>& f) {
  RgbeImage img;
  img.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double d[3], c[3];
      equirect_direction(x, y, w, h, d);
      f(d, c);
      float_to_rgbe(float(c[0]), float(c[1]), float(c[2]), img.row(y) + 4 * size_t(x));
    }
  return img;
}

// A smooth environment that tells every direction apart.
inline void direction_colour(const double d[3], double rgb[3]) {
  for (int k = 0; k < 3; ++k) rgb[k] = std::exp2(2.0 * d[k]);
}

}  // namespace hdrcast::test
