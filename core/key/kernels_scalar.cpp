// Scalar image-key kernels: the lane-templated body on one lane, the specification.
#include "key/body.h"

namespace hdrcast {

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
  static const KeyKernels kScalar = key_kernels_of<ScalarLanes>(KernelIsa::scalar);
  switch (isa) {
    case KernelIsa::scalar: return kScalar;
    case KernelIsa::sse2: return key_sse2::kernels();
    case KernelIsa::avx2: return key_avx2::kernels();
    case KernelIsa::avx512: return key_avx512::kernels();
  }
  return kScalar;
}

}  // namespace hdrcast
