// The two steps OpenEXR's ZIP and ZIPS compressions apply before deflate, undone: a byte
// predictor (each byte stored as its difference from the one before, plus 128) and a split of
// even and odd bytes into halves. The scalar functions specify them; the SSE2 ones (every
// x86-64 CPU has SSE2) are bit-exact twins.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// In place: t[0] kept, t[i] = t[i-1] + t[i] - 128 (mod 256).
void undo_zip_predictor_scalar(uint8_t* t, size_t n);
void undo_zip_predictor_sse2(uint8_t* t, size_t n);

// out[2j] = t[j], out[2j+1] = t[(n+1)/2 + j]: the first half holds the even bytes.
void interleave_zip_halves_scalar(const uint8_t* t, size_t n, uint8_t* out);
void interleave_zip_halves_sse2(const uint8_t* t, size_t n, uint8_t* out);

struct ZipReconstruct {
  void (*undo_predictor)(uint8_t*, size_t);
  void (*interleave)(const uint8_t*, size_t, uint8_t*);
};
// Scalar for the scalar kernel, else SSE2.
ZipReconstruct zip_reconstruct(KernelIsa isa);

}  // namespace hdrcast
