// The one place that picks the tone-mapping kernel table for an instruction set.
#include "tonemap/kernels.h"
#include "tonemap/kernels_internal.h"

namespace hdrcast {

const ToneKernels& tone_kernels(KernelIsa isa) {
  static constexpr KernelTables<ToneKernels> kTables{tonemap_scalar::kernels, tonemap_sse2::kernels,
                                                     tonemap_avx2::kernels,
                                                     tonemap_avx512::kernels};
  return kTables.pick(isa);
}

}  // namespace hdrcast
