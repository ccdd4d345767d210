// Scalar envmap kernels (the specification) and the double reference.
#include "envmap/body.h"
#include "simd/lanes_double.h"
#include "simd/lanes_scalar.h"

namespace hdrcast {

namespace {
void shade_row_scalar(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<ScalarLanes>(p, cube, y, rgb);
}
}  // namespace

void shade_row_reference(const ShadeParams& p, const CubeMap& cube, int y, double* rgb) {
  shading::shade_row_body<DoubleLanes>(p, cube, y, rgb);
}

namespace envmap_scalar {
const EnvmapKernels& kernels() {
  static const EnvmapKernels k{KernelIsa::scalar, shade_row_scalar};
  return k;
}
}  // namespace envmap_scalar

}  // namespace hdrcast
