// The one place that picks the tone-mapping kernel table for an instruction set.
#include "tonemap/kernels.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast {

const ToneKernels& tone_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return tonemap_scalar::kernels();
    case KernelIsa::sse2:
      return tonemap_sse2::kernels();
    case KernelIsa::avx2:
      return tonemap_avx2::kernels();
    case KernelIsa::avx512:
      return tonemap_avx512::kernels();
  }
  return tonemap_scalar::kernels();
}

}  // namespace hdrcast
