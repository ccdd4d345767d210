// The orbit camera and whole-frame rendering of envmap scenes.
#include "envmap/renderer.h"

#include <cmath>
#include <numbers>

namespace hdrcast {

ShadeParams shade_params(const EnvmapSettings& s, double t) {
  constexpr double deg = std::numbers::pi / 180;
  ShadeParams p;
  p.width = s.width;
  p.height = s.height;
  const double az = (s.camera.start_deg + s.camera.degrees_per_second * t) * deg;
  const double el = s.camera.elevation_deg * deg;
  const double dist = s.camera.distance;
  p.eye[0] = dist * std::cos(el) * std::cos(az);
  p.eye[1] = dist * std::sin(el);
  p.eye[2] = dist * std::cos(el) * std::sin(az);
  for (int k = 0; k < 3; ++k) p.forward[k] = -p.eye[k] / dist;
  // right = forward x (0, 1, 0), up = right x forward; both unit, then scaled to the view.
  double right[3] = {-p.forward[2], 0, p.forward[0]};
  const double rl = std::hypot(right[0], right[2]);
  for (double& v : right) v /= rl;
  const double up[3] = {right[1] * p.forward[2] - right[2] * p.forward[1],
                        right[2] * p.forward[0] - right[0] * p.forward[2],
                        right[0] * p.forward[1] - right[1] * p.forward[0]};
  const double tan_half = std::tan(s.camera.fov_deg * deg / 2);
  const double aspect = double(s.width) / s.height;
  for (int k = 0; k < 3; ++k) {
    p.right[k] = right[k] * tan_half * aspect;
    p.up[k] = up[k] * tan_half;
  }
  p.shape = s.object.shape;
  p.radius = s.object.radius;
  p.minor_radius = s.object.minor_radius;
  for (int k = 0; k < 3; ++k) p.model_color[k] = s.object.color[size_t(k)];
  p.reflectivity = s.object.reflectivity;
  p.background = s.background;
  p.mode = s.mode;
  return p;
}

void EnvmapRenderer::render(const CubeMap& cube, double t, FloatImage& out, RowRunner* rows) const {
  const ShadeParams p = shade_params(settings_, t);
  out.resize(p.width, p.height);
  SerialRows serial;
  (rows ? *rows : serial).run(p.height, 8, [&](int begin, int end, int) {
    for (int y = begin; y < end; ++y) kernels_.shade_row(p, cube, y, out.row(y));
  });
}

void render_envmap_reference(const EnvmapSettings& settings, const CubeMap& cube, double t,
                             std::vector<double>& out) {
  const ShadeParams p = shade_params(settings, t);
  out.resize(size_t(p.width) * size_t(p.height) * 3);
  for (int y = 0; y < p.height; ++y)
    shade_row_reference(p, cube, y, out.data() + size_t(y) * size_t(p.width) * 3);
}

ToneSettings envmap_tone_settings(const Scene& scene) {
  ToneSettings t = scene.tonemap;
  if (scene.envmap.mode == EnvmapMode::mirror) t.mirror = true;
  return t;
}

}  // namespace hdrcast
