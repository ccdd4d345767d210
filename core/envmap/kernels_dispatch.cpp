// The one place that picks the shader's kernel table for an instruction set.
#include "envmap/kernels.h"

namespace hdrcast {

namespace envmap_scalar {
const EnvmapKernels& kernels();
}
namespace envmap_sse2 {
const EnvmapKernels& kernels();
}
namespace envmap_avx2 {
const EnvmapKernels& kernels();
}
namespace envmap_avx512 {
const EnvmapKernels& kernels();
}

const EnvmapKernels& envmap_kernels(KernelIsa isa) {
  static constexpr KernelTables<EnvmapKernels> kTables{
      envmap_scalar::kernels, envmap_sse2::kernels, envmap_avx2::kernels, envmap_avx512::kernels};
  return kTables.pick(isa);
}

}  // namespace hdrcast
