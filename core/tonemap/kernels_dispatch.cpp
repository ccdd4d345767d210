// The one place that picks the tone-mapping kernel table for an instruction set.
#include "tonemap/kernels.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast {

const ToneKernels& tone_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return tone_scalar::kernels();
    case KernelIsa::sse2:
      return tone_sse2::kernels();
    case KernelIsa::avx2:
      return tone_avx2::kernels();
    case KernelIsa::avx512:
      return tone_avx512::kernels();
  }
  return tone_scalar::kernels();
}

}  // namespace hdrcast
