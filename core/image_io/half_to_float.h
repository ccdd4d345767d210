// IEEE half to float: the scalar conversion that specifies it, and F16C's vcvtph2ps where the
// CPU has it (bit-exact to the scalar one for all 65 536 halves, NaNs included).
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// One half's bits as the float it is exactly (a signalling NaN comes back quiet, as F16C does).
float half_to_float(uint16_t h);

// n halves to n floats; `in` and `out` must not overlap.
using HalfRowKernel = void (*)(const uint16_t* in, float* out, size_t n);
void half_row_to_float_scalar(const uint16_t* in, float* out, size_t n);
void half_row_to_float_f16c(const uint16_t* in, float* out, size_t n);  // needs F16C and AVX

// Whether the CPU has F16C (CPUID 1, ECX bit 29).
bool cpu_has_f16c();

// The conversion for `isa`: F16C for avx2 and avx512 (every such CPU has it), else scalar.
HalfRowKernel half_row_kernel(KernelIsa isa);

}  // namespace hdrcast
