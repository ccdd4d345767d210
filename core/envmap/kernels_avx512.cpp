// AVX-512 envmap kernels: the shader of envmap/body.h on kEnvmapChains vectors of
// Avx512Lanes a step (independent chains, see simd/lanes_pair.h).
#include "envmap/body.h"
#include "simd/lanes_avx512.h"
#include "simd/lanes_pair.h"

namespace hdrcast::envmap_avx512 {
namespace {
void shade_row(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<ChainLanes<Avx512Lanes, shading::kEnvmapChains>>(p, cube, y, rgb);
}
}  // namespace

const EnvmapKernels& kernels() {
  static const EnvmapKernels k{KernelIsa::avx512, shade_row};
  return k;
}

}  // namespace hdrcast::envmap_avx512
