// The one place that picks the image-key kernel table for an instruction set.
#include "key/kernels.h"

namespace hdrcast {

namespace key_scalar {
const KeyKernels& kernels();
}
namespace key_sse2 {
const KeyKernels& kernels();
}
namespace key_avx2 {
const KeyKernels& kernels();
}
namespace key_avx512 {
const KeyKernels& kernels();
}

const KeyKernels& key_kernels(KernelIsa isa) {
  static constexpr KernelTables<KeyKernels> kTables{key_scalar::kernels, key_sse2::kernels,
                                                    key_avx2::kernels, key_avx512::kernels};
  return kTables.pick(isa);
}

}  // namespace hdrcast
