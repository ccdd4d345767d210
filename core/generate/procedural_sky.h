// A deterministic procedural daylight sky (equirectangular, 2:1): sun, glow, clouds and ground.
#pragma once

#include <cstdint>

#include "base/image.h"

namespace hdrcast {

struct SkyParams {
  double sun_elevation_deg = 35.0;  // -10 (before dawn) .. 90 (zenith)
  double sun_azimuth_deg = 120.0;
  double sun_radiance = 2.0e4;   // sun disk, about 1e5 times the shadowed ground at noon
  double sun_radius_deg = 0.27;  // the real sun; generators widen it to stay a few pixels
  double cloudiness = 0.45;      // 0 clear .. 1 overcast
  double grain = 0.01;           // relative sensor noise, as real captures have
  uint64_t seed = 1;
};

// The sky's radiance towards unit direction d (y up), without sensor grain.
struct Rgb {
  double r, g, b;
};
Rgb sky_radiance(const SkyParams& params, const double d[3]);

// Renders width x height equirectangular (any aspect; 2:1 covers the sphere once), grain
// included. Same bytes for the same parameters on every machine: hashing, no std
// distributions.
void render_sky(const SkyParams& params, int width, int height, FloatImage& out);

// Value noise and fractal noise in [0, 1), for every procedural generator.
double value_noise(double x, double y, uint64_t seed);
double fractal_noise(double x, double y, int octaves, uint64_t seed);
// A uniform number in [0, 1) from integer coordinates.
double hash_unit(uint64_t a, uint64_t b, uint64_t seed);

}  // namespace hdrcast
