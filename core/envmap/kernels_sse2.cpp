// SSE2 envmap kernels: the shader of envmap/body.h on kEnvmapChains vectors of
// Sse2Lanes a step (independent chains, see simd/lanes_pair.h).
#include "envmap/body.h"
#include "simd/lanes_pair.h"
#include "simd/lanes_sse2.h"

namespace hdrcast::envmap_sse2 {
namespace {
void shade_row(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<ChainLanes<Sse2Lanes, shading::kEnvmapChains>>(p, cube, y, rgb);
}
}  // namespace

const EnvmapKernels& kernels() {
  static const EnvmapKernels k{KernelIsa::sse2, shade_row};
  return k;
}

}  // namespace hdrcast::envmap_sse2
