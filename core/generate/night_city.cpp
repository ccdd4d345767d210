// night-city: a dark street with point lights of 1e4 and single-pixel glints: the hot-pixel case.
#include <cmath>

#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

constexpr double kLampRadiance = 1.0e4;
constexpr double kGlintRadiance = 5.0e4;

void render_night_city(const GeneratorRequest& r, int index, RgbeImage& out) {
  const double pan = index * 0.6;  // pixels per frame the street slides by
  FloatImage img;
  img.resize(r.width, r.height);
  const double horizon = r.height * 0.55;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const double wx = x + pan;
      double c[3];
      if (y < horizon) {
        // Buildings against a dark sky: facades with a few lit windows.
        const double skyline = horizon * (0.25 + 0.5 * value_noise(std::floor(wx / 40), 0, r.seed));
        if (y < skyline) {
          c[0] = 0.004;
          c[1] = 0.005;
          c[2] = 0.012;
        } else {
          const int wi = int(std::floor(wx / 7)), wj = int(std::floor(y / 9.0));
          const bool window = std::fmod(wx, 7) > 2 && std::fmod(y, 9.0) > 3 &&
                              hash_unit(uint64_t(wi), uint64_t(wj), r.seed) > 0.7;
          const double l =
              window ? 0.8 + 1.5 * hash_unit(uint64_t(wi), uint64_t(wj), r.seed + 1) : 0.01;
          c[0] = l * 1.2;
          c[1] = l;
          c[2] = l * 0.6;
        }
      } else {
        // The street: wet asphalt lit faintly.
        const double l = 0.02 * (0.5 + fractal_noise(wx * 0.05, y * 0.2, 3, r.seed + 5));
        c[0] = c[1] = c[2] = l;
      }
      // Street lamps: small discs of 1e4 with a halo, every 60 pixels.
      const double lamp_x = std::round(wx / 60) * 60 - pan, lamp_y = horizon - 8;
      const double d2 = (x - lamp_x) * (x - lamp_x) + (y - lamp_y) * (y - lamp_y);
      const double lamp = d2 < 4 ? kLampRadiance : kLampRadiance * 0.002 * std::exp(-d2 / 60);
      c[0] += lamp;
      c[1] += lamp * 0.8;
      c[2] += lamp * 0.45;
      float* p = img.row(y) + 3 * size_t(x);
      for (int k = 0; k < 3; ++k) p[k] = float(c[k]);
    }
  // A few single-pixel glints (reflections off chrome and wet stones) that twinkle.
  for (int g = 0; g < 6; ++g) {
    if (hash_unit(uint64_t(g), uint64_t(index / 3), r.seed + 11) < 0.4) continue;
    const int x = int(hash_unit(uint64_t(g), 1, r.seed + 13) * (r.width - 1));
    const int y = int(horizon + hash_unit(uint64_t(g), 2, r.seed + 13) * (r.height - horizon - 1));
    float* p = img.row(y) + 3 * size_t(x);
    p[0] = p[1] = p[2] = float(kGlintRadiance);
  }
  encode_rgbe_image(img, out);
}

void configure_night_city(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::exp;
  s.key.ignore_bright = 0.01;  // one hot pixel or lamp must not darken the street
  s.bloom = BloomSettings{};
  s.blue_shift = true;
}

}  // namespace

SequenceGenerator night_city_generator() {
  return {"night-city",
          "dark street, lamps of 1e4 and single-pixel glints: hot pixels, bloom and blue shift",
          320,
          180,
          90,
          30.0,
          false,
          render_night_city,
          configure_night_city};
}

}  // namespace hdrcast
