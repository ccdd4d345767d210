// Which instruction set the SIMD kernels use: detected once from the CPU, forced with
// HDRCAST_KERNEL.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace hdrcast {

// avx512 is F + BW + DQ; kernels without an AVX-512 body (the RGBE decoder's) use AVX2 there.
enum class KernelIsa { scalar, sse2, avx2, avx512 };

std::string_view to_string(KernelIsa isa);
std::optional<KernelIsa> kernel_isa_from_string(std::string_view name);

bool cpu_supports(KernelIsa isa);
// Every ISA this CPU runs, scalar first.
std::vector<KernelIsa> supported_kernel_isas();
// The best ISA this CPU supports.
KernelIsa best_kernel_isa();
// "auto" picks the best; a named one must be supported. Used for --kernel and HDRCAST_KERNEL.
Result<KernelIsa> resolve_kernel_isa(std::string_view name);
// The ISA the process uses unless told otherwise: HDRCAST_KERNEL if set, else the best.
// An unsupported or unknown HDRCAST_KERNEL is an error.
Result<KernelIsa> default_kernel_isa();

// /proc/cpuinfo's model name with its family and model, e.g. "AMD EPYC (family 26, model 2)".
std::string cpu_description();

// A kernel family's table for each instruction set, as its kernel files define them; the
// family's kernels_dispatch.cpp picks one. (A family without an AVX-512 body names its AVX2
// table there.)
template <class Table>
struct KernelTables {
  const Table& (*scalar)();
  const Table& (*sse2)();
  const Table& (*avx2)();
  const Table& (*avx512)();

  const Table& pick(KernelIsa isa) const {
    switch (isa) {
      case KernelIsa::scalar:
        return scalar();
      case KernelIsa::sse2:
        return sse2();
      case KernelIsa::avx2:
        return avx2();
      case KernelIsa::avx512:
        return avx512();
    }
    return scalar();
  }
};

}  // namespace hdrcast
