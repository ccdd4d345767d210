// strobe: a room lit by a light flashing at 10 Hz, rendered at 30 fps: the flicker case.
#include <cmath>

#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

constexpr double kFlashHz = 10.0;
constexpr double kAmbient = 0.02;
constexpr double kFlash = 12.0;  // keys about 100x apart, lit against unlit

void render_strobe(const GeneratorRequest& r, int index, RgbeImage& out) {
  const double phase = index / r.fps * kFlashHz;
  const bool lit = phase - std::floor(phase) < 0.5;  // square wave, half on
  FloatImage img;
  img.resize(r.width, r.height);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const double u = (x + 0.5) / r.width, v = (y + 0.5) / r.height;
      const bool floor = v > 0.65;
      const double albedo = (floor ? 0.25 : 0.55) *
                            (0.6 + 0.8 * fractal_noise(u * 12, v * (floor ? 30 : 8), 4, r.seed));
      const double dx = u - 0.5, dy = v - 0.1;  // the strobe hangs near the ceiling
      const double falloff = 1 / (1 + 25 * (dx * dx + dy * dy));
      const bool lamp = dx * dx + dy * dy < 0.0009;
      double l = albedo * (kAmbient + (lit ? kFlash * falloff : 0));
      if (lamp) l = lit ? 2000.0 : 0.05;
      float* p = img.row(y) + 3 * size_t(x);
      p[0] = float(l);
      p[1] = float(l * 0.97);
      p[2] = float(l * 1.05);
    }
  encode_rgbe_image(img, out);
}

void configure_strobe(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::exp;
}

}  // namespace

SequenceGenerator strobe_generator() {
  return {"strobe",
          "a room lit by a 10 Hz flash, at 30 fps: lit and unlit keys about 100x apart",
          256,
          144,
          90,
          30.0,
          false,
          render_strobe,
          configure_strobe};
}

}  // namespace hdrcast
