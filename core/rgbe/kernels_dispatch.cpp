// The one place that picks the RGBE kernel table for an instruction set.
#include "rgbe/kernels.h"
#include "rgbe/kernels_internal.h"

namespace hdrcast {

const RgbeKernels& rgbe_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return rgbe_scalar::kernels();
    case KernelIsa::sse2:
      return rgbe_sse2::kernels();
    case KernelIsa::avx2:
    case KernelIsa::avx512:
      return rgbe_avx2::kernels();  // the decoder has no AVX-512 body
  }
  return rgbe_scalar::kernels();
}

}  // namespace hdrcast
