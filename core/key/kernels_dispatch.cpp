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
  switch (isa) {
    case KernelIsa::scalar:
      return key_scalar::kernels();
    case KernelIsa::sse2:
      return key_sse2::kernels();
    case KernelIsa::avx2:
      return key_avx2::kernels();
    case KernelIsa::avx512:
      return key_avx512::kernels();
  }
  return key_scalar::kernels();
}

}  // namespace hdrcast
