// cuts: hard cuts every second between shots whose keys differ by 1e3 to 1e6.
#include <array>
#include <cmath>

#include "generate/camera.h"
#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "key/key_meter.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

// The key of each shot in turn: neighbours differ by 1e6, 1e3, 1e4, 1e5, 1e3.
constexpr std::array<double, 5> kShotKeys = {1e-3, 1e3, 1.0, 1e4, 0.1};

void render(const GeneratorRequest& r, int index, RgbeImage& out) {
  const int shot = int(index / r.fps) % int(kShotKeys.size());
  SkyParams sky;
  sky.seed = r.seed + uint64_t(shot) * 17;
  sky.sun_elevation_deg = 10 + 15 * shot;
  sky.sun_radius_deg = 2;
  sky.cloudiness = 0.2 + 0.15 * shot;
  PinholeCamera cam{72.0 * shot + index * 0.3, -5.0 + 4 * shot, 70};
  FloatImage img;
  img.resize(r.width, r.height);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      double d[3];
      cam.direction(x, y, r.width, r.height, d);
      const Rgb c = sky_radiance(sky, d);
      float* p = img.row(y) + 3 * size_t(x);
      p[0] = float(c.r);
      p[1] = float(c.g);
      p[2] = float(c.b);
    }
  // Scale the shot so its key is the one it stands for.
  const float scale = float(kShotKeys[size_t(shot)] / reference_key(img, 1e-9));
  for (float& v : img.rgb) v *= scale;
  encode_rgbe_image(img, out);
}

void configure(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::asym;
  s.adaptation.speed_up = 3.0;
  s.adaptation.speed_down = 1.0;
  s.adaptation.cut_detection = true;
}

}  // namespace

SequenceGenerator cuts_generator() {
  return {"cuts",   "a hard cut every second between shots whose keys differ by 1e3 to 1e6",
          256,      128,
          150,      30.0,
          false,    render,
          configure};
}

}  // namespace hdrcast
