// The wavelet of OpenEXR's PIZ compression undone: a 2D Haar-like transform, applied level by
// level from the coarsest, in place on one channel's plane of 16-bit values. With values below
// 2^14 it is exact integer arithmetic on 16 bits; otherwise it wraps modulo 2^16. The scalar
// function specifies it (OpenEXR's order of operations); the SSE2 one is its bit-exact twin.
#pragma once

#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// The plane at `in`: nx x ny values, `ox` apart along x and `oy` apart along y (ox is 1 for a
// half channel, 2 for each half of a float or uint one). `max_value` is the largest value the
// plane held before the transform, which decides the arithmetic.
void undo_piz_wavelet_scalar(uint16_t* in, int nx, int ox, int ny, int oy, uint16_t max_value);
void undo_piz_wavelet_sse2(uint16_t* in, int nx, int ox, int ny, int oy, uint16_t max_value);

using PizWaveletKernel = void (*)(uint16_t*, int, int, int, int, uint16_t);
// Scalar for the scalar kernel, else SSE2 (every x86-64 CPU has it).
PizWaveletKernel piz_wavelet_kernel(KernelIsa isa);

}  // namespace hdrcast
