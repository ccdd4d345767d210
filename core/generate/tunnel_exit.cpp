// tunnel-exit: a dark tunnel (luminance ~0.01) opening to daylight (~1000) within a few
// frames, then into the next tunnel: the stiff step for adaptation.
#include <cmath>
#include <numbers>

#include "generate/camera.h"
#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

constexpr double kDaylightScale = 2400;  // sky_radiance * this: a key of about 1000 outside

double tunnel_wall(double angle, double depth, double time, uint64_t seed) {
  const double texture = 0.4 + 1.2 * fractal_noise(angle * 4, depth * 2, 4, seed);
  double l = 0.01 * texture / (1 + 0.02 * depth);
  // Ceiling lamps every few metres, moving past as the car drives.
  const double lamp_phase = depth * 0.25 + time * 2.0;
  const double frac = lamp_phase - std::floor(lamp_phase);
  const double ceiling = std::cos(angle + std::numbers::pi / 2);  // image y runs down: -pi/2 is up
  if (frac < 0.04 && ceiling > 0.97) l += 3.0 / (1 + 0.05 * depth);
  return l;
}

void render_tunnel_exit(const GeneratorRequest& r, int index, RgbeImage& out) {
  const double t = r.frames > 1 ? double(index) / (r.frames - 1) : 0.0;
  const double time = index / r.fps;
  // The exit's apparent radius (in heights) and the next tunnel's mouth, by phase.
  double exit_radius = 0, mouth_radius = 0;
  bool outside_visible = true;
  if (t < 0.25) {
    exit_radius = 0.02 + 0.1 * t;  // far away, slowly nearer
  } else if (t < 0.30) {
    exit_radius = 0.045 + std::pow((t - 0.25) / 0.05, 3) * 1.6;  // bursts out in a few frames
  } else if (t < 0.67) {
    exit_radius = 10;
  } else if (t < 0.72) {
    exit_radius = 10;
    mouth_radius =
        0.05 + std::pow((t - 0.67) / 0.05, 2) * 1.6;  // the next tunnel swallows the view
  } else {
    outside_visible = false;
  }
  SkyParams sky;
  sky.sun_elevation_deg = 50;
  sky.seed = r.seed;
  sky.sun_radius_deg = 1.5;
  PinholeCamera cam{0, 3, 75};
  FloatImage img;
  img.resize(r.width, r.height);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const double u = (x + 0.5 - r.width / 2.0) / r.height,
                   v = (y + 0.5 - r.height / 2.0) / r.height;
      const double rho = std::sqrt(u * u + v * v);
      const bool daylight = outside_visible && rho < exit_radius && rho >= mouth_radius;
      double c[3];
      if (daylight) {
        double d[3];
        cam.direction(x, y, r.width, r.height, d);
        const Rgb s = sky_radiance(sky, d);
        c[0] = s.r * kDaylightScale;
        c[1] = s.g * kDaylightScale;
        c[2] = s.b * kDaylightScale;
      } else {
        const double l = tunnel_wall(std::atan2(v, u), 0.5 / std::max(rho, 0.02), time, r.seed);
        c[0] = l * 1.1;  // sodium-tinted
        c[1] = l;
        c[2] = l * 0.7;
      }
      const double grain =
          1 + 0.01 * (hash_unit(uint64_t(x), uint64_t(y) + uint64_t(index) * 7919, r.seed) * 2 - 1);
      float* p = img.row(y) + 3 * size_t(x);
      for (int k = 0; k < 3; ++k) p[k] = float(c[k] * grain);
    }
  encode_rgbe_image(img, out);
}

void configure_tunnel_exit(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::asym;
  s.adaptation.speed_up = 3.0;
  s.adaptation.speed_down = 1.0;
}

}  // namespace

SequenceGenerator tunnel_exit_generator() {
  return {"tunnel-exit",
          "dark tunnel (~0.01) to daylight (~1000) in a few frames and back: the stiff step",
          320,
          180,
          120,
          30.0,
          false,
          render_tunnel_exit,
          configure_tunnel_exit};
}

}  // namespace hdrcast
