// AVX-512 shade kernels: the shader of envmap/body.h on kShadeChains vectors of
// Avx512Lanes a step (independent chains, see simd/lanes_pair.h).
#include "envmap/body.h"
#include "simd/lanes_avx512.h"
#include "simd/lanes_pair.h"

namespace hdrcast::envmap_avx512 {
namespace {
void shade_row(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<ChainLanes<Avx512Lanes, shading::kShadeChains>>(p, cube, y, rgb);
}
}  // namespace

const ShadeKernels& kernels() {
  static const ShadeKernels k{KernelIsa::avx512, shade_row};
  return k;
}

}  // namespace hdrcast::envmap_avx512
