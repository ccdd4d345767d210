// The one place that picks the RGBE kernel table for an instruction set.
#include "rgbe/kernels.h"
#include "rgbe/kernels_internal.h"

namespace hdrcast {

const RgbeKernels& rgbe_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return scalar::kernels();
    case KernelIsa::sse2:
      return sse2::kernels();
    case KernelIsa::avx2:
    case KernelIsa::avx512:
      return avx2::kernels();  // the decoder has no AVX-512 body
  }
  return scalar::kernels();
}

}  // namespace hdrcast
