// The one place that picks the shader's kernel table for an instruction set.
#include "envmap/kernels.h"

namespace hdrcast {

namespace envmap_scalar {
const ShadeKernels& kernels();
}
namespace envmap_sse2 {
const ShadeKernels& kernels();
}
namespace envmap_avx2 {
const ShadeKernels& kernels();
}
namespace envmap_avx512 {
const ShadeKernels& kernels();
}

const ShadeKernels& shade_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return envmap_scalar::kernels();
    case KernelIsa::sse2:
      return envmap_sse2::kernels();
    case KernelIsa::avx2:
      return envmap_avx2::kernels();
    case KernelIsa::avx512:
      return envmap_avx512::kernels();
  }
  return envmap_scalar::kernels();
}

}  // namespace hdrcast
