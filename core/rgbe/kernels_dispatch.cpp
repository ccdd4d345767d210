// The one place that picks the RGBE kernel table for an instruction set.
#include "rgbe/kernels.h"
#include "rgbe/kernels_internal.h"

namespace hdrcast {

const RgbeKernels& rgbe_kernels(KernelIsa isa) {
  // The decoder has no AVX-512 body: AVX-512 machines run its AVX2 table.
  static constexpr KernelTables<RgbeKernels> kTables{rgbe_scalar::kernels, rgbe_sse2::kernels,
                                                     rgbe_avx2::kernels, rgbe_avx2::kernels};
  return kTables.pick(isa);
}

}  // namespace hdrcast
