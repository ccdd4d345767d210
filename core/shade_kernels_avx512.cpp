// AVX-512 shade kernels: the shader of envmap_shader.h on pairs of Avx512Lanes (two
// independent chains a loop, see lanes_pair.h).
#include "envmap_shader.h"
#include "lanes_avx512.h"
#include "lanes_pair.h"

namespace hdrcast::shade_avx512 {
namespace {
void shade_row(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<PairLanes<Avx512Lanes>>(p, cube, y, rgb);
}
}  // namespace

const ShadeKernels& kernels() {
  static const ShadeKernels k{KernelIsa::avx512, shade_row};
  return k;
}

}  // namespace hdrcast::shade_avx512
