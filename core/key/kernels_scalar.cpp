// Scalar image-key kernels: the lane-templated body on one lane, the specification.
#include "key/body.h"

namespace hdrcast::key_scalar {

const KeyKernels& kernels() {
  static const KeyKernels k = key_kernels_of<ScalarLanes>(KernelIsa::scalar);
  return k;
}

}  // namespace hdrcast::key_scalar
