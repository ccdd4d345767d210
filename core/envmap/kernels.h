// The environment-mapping shader as a table of row kernels per instruction set, plus the
// double-precision reference. All come from one shader written once (envmap/body.h).
#pragma once

#include "base/kernel_isa.h"
#include "envmap/cube_map.h"
#include "scene/scene.h"

namespace hdrcast {

// One frame's uniforms, in double; the float kernels round each to float once per row.
struct ShadeParams {
  int width = 0, height = 0;
  double eye[3] = {0, 0, 3};
  double forward[3] = {0, 0, -1};  // unit, towards the object's centre
  double right[3] = {1, 0, 0};  // scaled by tan(fov / 2) * aspect: ndc x in [-1, 1] spans the view
  double up[3] = {0, 1, 0};     // scaled by tan(fov / 2)
  ShapeKind shape = ShapeKind::sphere;
  double radius = 1.0;         // sphere radius, or the torus's ring radius
  double minor_radius = 0.35;  // the torus's tube
  double model_color[3] = {0, 0, 0.4};
  double reflectivity = 0.2;
  bool background = true;
  EnvmapMode mode = EnvmapMode::mirror;
};

// The uniforms of `settings` at time t (seconds): the camera orbits the object's centre.
ShadeParams shade_params(const EnvmapSettings& settings, double t);

struct EnvmapKernels {
  KernelIsa isa;
  // Row y as linear RGB, 3 floats a pixel. Mirror mode reads cube.rgbe; exact, cube.linear.
  void (*shade_row)(const ShadeParams& p, const CubeMap& cube, int y, float* rgb);
};

const EnvmapKernels& envmap_kernels(KernelIsa isa);

// The same shader in double with exact library math: the reference of the stage.
void shade_row_reference(const ShadeParams& p, const CubeMap& cube, int y, double* rgb);

}  // namespace hdrcast
