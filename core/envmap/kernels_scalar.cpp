// Scalar shade kernels (the specification), the double reference and the kernel table.
#include "envmap/body.h"
#include "simd/lanes_double.h"
#include "simd/lanes_scalar.h"

namespace hdrcast {

namespace shade_sse2 {
const ShadeKernels& kernels();
}
namespace shade_avx2 {
const ShadeKernels& kernels();
}
namespace shade_avx512 {
const ShadeKernels& kernels();
}

namespace {
void shade_row_scalar(const ShadeParams& p, const CubeMap& cube, int y, float* rgb) {
  shading::shade_row_body<ScalarLanes>(p, cube, y, rgb);
}
}  // namespace

void shade_row_reference(const ShadeParams& p, const CubeMap& cube, int y, double* rgb) {
  shading::shade_row_body<DoubleLanes>(p, cube, y, rgb);
}

const ShadeKernels& shade_kernels(KernelIsa isa) {
  static const ShadeKernels kScalar{KernelIsa::scalar, shade_row_scalar};
  switch (isa) {
    case KernelIsa::scalar: return kScalar;
    case KernelIsa::sse2: return shade_sse2::kernels();
    case KernelIsa::avx2: return shade_avx2::kernels();
    case KernelIsa::avx512: return shade_avx512::kernels();
  }
  return kScalar;
}

}  // namespace hdrcast
