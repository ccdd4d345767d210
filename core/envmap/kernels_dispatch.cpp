// The one place that picks the shader's kernel table for an instruction set.
#include "envmap/kernels.h"

namespace hdrcast {

namespace shade_scalar {
const ShadeKernels& kernels();
}
namespace shade_sse2 {
const ShadeKernels& kernels();
}
namespace shade_avx2 {
const ShadeKernels& kernels();
}
namespace shade_avx512 {
const ShadeKernels& kernels();
}

const ShadeKernels& shade_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return shade_scalar::kernels();
    case KernelIsa::sse2:
      return shade_sse2::kernels();
    case KernelIsa::avx2:
      return shade_avx2::kernels();
    case KernelIsa::avx512:
      return shade_avx512::kernels();
  }
  return shade_scalar::kernels();
}

}  // namespace hdrcast
