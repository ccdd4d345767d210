// The procedural sky: an analytic gradient sky with sun and glow over a noise-textured ground.
#include "generate/procedural_sky.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hdrcast {
namespace {

uint64_t mix64(uint64_t z) {  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double smooth(double t) {
  return t * t * (3 - 2 * t);
}

}  // namespace

double hash_unit(uint64_t a, uint64_t b, uint64_t seed) {
  const uint64_t h =
      mix64(a * 0x9e3779b97f4a7c15ULL ^ mix64(b + 0x632be59bd9b4e019ULL) ^ mix64(seed));
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

double value_noise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = uint64_t(int64_t(fx)), iy = uint64_t(int64_t(fy));
  const double tx = smooth(x - fx), ty = smooth(y - fy);
  const double a = hash_unit(ix, iy, seed), b = hash_unit(ix + 1, iy, seed);
  const double c = hash_unit(ix, iy + 1, seed), d = hash_unit(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

double fractal_noise(double x, double y, int octaves, uint64_t seed) {
  double sum = 0, amplitude = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * value_noise(x, y, seed + uint64_t(o) * 101);
    norm += amplitude;
    x *= 2.03;
    y *= 2.03;
    amplitude *= 0.5;
  }
  return sum / norm;
}

Rgb sky_radiance(const SkyParams& p, const double d[3]) {
  constexpr double pi = std::numbers::pi;
  const double se = p.sun_elevation_deg * pi / 180, sa = p.sun_azimuth_deg * pi / 180;
  const double sun[3] = {std::cos(se) * std::cos(sa), std::sin(se), std::cos(se) * std::sin(sa)};
  const double day = std::clamp((p.sun_elevation_deg + 8.0) / 40.0, 0.0, 1.0);  // dawn to day
  const double sky_level = 0.02 + 1.5 * day * day;
  const double sun_cos = std::cos(p.sun_radius_deg * pi / 180);
  const double sun_light = p.sun_radiance * 2.5e-5 * std::max(0.0, sun[1]);  // on the ground
  const double cos_sun = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
  double r, g, b;
  if (d[1] >= 0) {
    // Sky: blue zenith to pale, warm horizon; warmer still at dawn.
    const double h = std::pow(1 - d[1], 4);
    const double warm = (1 - day) * 0.6;
    r = sky_level * ((0.18 + warm) * (1 - h) + (0.95 + warm) * h);
    g = sky_level * (0.32 * (1 - h) + (0.85 + warm * 0.3) * h);
    b = sky_level * (0.85 * (1 - h) + 0.9 * h);
    const double glow = std::pow(std::max(0.0, cos_sun), 64) * 40 * sky_level +
                        std::pow(std::max(0.0, cos_sun), 6) * 2 * sky_level;
    r += glow * 1.1;
    g += glow;
    b += glow * 0.8;
    // Clouds on a plane above the viewer: seamless all round, thinning towards the horizon.
    const double u = d[0] / (d[1] + 0.08) * 1.5, v = d[2] / (d[1] + 0.08) * 1.5;
    const double cloud =
        smooth(std::clamp((fractal_noise(u, v, 5, p.seed) - (1 - p.cloudiness)) * 3, 0.0, 1.0)) *
        std::min(1.0, d[1] * 6);
    const double cloud_light = sky_level * (0.9 + 3 * std::max(0.0, cos_sun));
    r = r * (1 - cloud) + cloud_light * cloud;
    g = g * (1 - cloud) + cloud_light * cloud * 0.98;
    b = b * (1 - cloud) + cloud_light * cloud * 0.95;
    if (cos_sun > sun_cos && sun[1] > -0.05) {
      const double s = p.sun_radiance * (1 - 0.6 * cloud);
      r = s;
      g = s * 0.96;
      b = s * 0.88;
    }
  } else {
    // Ground: textured albedo, lit by the sun where not in (noise) shadow, plus sky light.
    const double u = d[0] / -d[1], v = d[2] / -d[1];
    const double albedo = 0.05 + 0.3 * fractal_noise(u * 3, v * 3, 6, p.seed + 7);
    const double shadow = fractal_noise(u * 0.7 + 13, v * 0.7, 4, p.seed + 9) > 0.55 ? 0.0 : 1.0;
    const double light = sun_light * shadow + sky_level * 0.15;
    const double fog = std::exp(d[1] * 8);  // distance haze towards the horizon
    r = albedo * light * 0.9 * (1 - fog) + sky_level * 0.9 * fog;
    g = albedo * light * 1.0 * (1 - fog) + sky_level * 0.85 * fog;
    b = albedo * light * 0.7 * (1 - fog) + sky_level * 0.8 * fog;
  }
  return {r, g, b};
}

void render_sky(const SkyParams& p, int width, int height, FloatImage& out) {
  out.resize(width, height);
  constexpr double pi = std::numbers::pi;
  for (int y = 0; y < height; ++y) {
    const double theta = (y + 0.5) / height * pi;  // 0 at the zenith
    for (int x = 0; x < width; ++x) {
      const double phi = (x + 0.5) / width * 2 * pi;
      const double d[3] = {std::sin(theta) * std::cos(phi), std::cos(theta),
                           std::sin(theta) * std::sin(phi)};
      const Rgb c = sky_radiance(p, d);
      const double n = 1 + p.grain * (hash_unit(uint64_t(x), uint64_t(y), p.seed + 3) * 2 - 1);
      float* px = out.row(y) + 3 * size_t(x);
      px[0] = float(c.r * n);
      px[1] = float(c.g * n);
      px[2] = float(c.b * n);
    }
  }
}

}  // namespace hdrcast
