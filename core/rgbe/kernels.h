// The inner loops of RGBE decoding as a table of kernels, one table per instruction set.
// Public signatures use plain pointers and counts only; the scalar table is the specification.
#pragma once

#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// Why an RLE channel could not be expanded, and where.
struct RleFault {
  enum class Kind { none, truncated, zero_count, run_past_end, literal_past_end };
  Kind kind = Kind::none;
  int position = 0;  // pixel index within the channel where the code starts
  int count = 0;     // the run or literal length the code asked for
  int offset = 0;    // byte of the faulting code, counted from the channel's first byte
};

// How mantissa and exponent bytes become a float:
//   (m + mantissa_offset) * 2^(E - 136), E = 0 is black,
// with mantissa_offset 0 for m / 256 * 2^(E-128) and 0.5 for Radiance's (m + 0.5) / 256 *
// 2^(E-128). Every such value is exactly representable in float, subnormals (E < 10)
// included, so the result is exact in every kernel; the optional per-channel scale
// (1 / (EXPOSURE * COLORCORR)) is one more multiply, rounded once.
struct RgbeToFloatParams {
  float mantissa_offset = 0.5f;
  bool scaled = false;
  float scale[3] = {1.0f, 1.0f, 1.0f};
};
constexpr int kRgbeExponentBias = 136;  // 128 for the exponent, 8 for the mantissa byte

// Bytes past the end of a channel that expand_rle_channel may overwrite.
constexpr int kRleStoreSlack = 160;

struct RgbeKernels {
  KernelIsa isa;

  // Expands one new-RLE channel of `count` bytes from [src, end) into dst.
  // Returns the first byte after the channel, or nullptr with *fault filled.
  // dst must have room for count + kRleStoreSlack bytes (the kernels may store past count).
  const uint8_t* (*expand_rle_channel)(const uint8_t* src, const uint8_t* end, uint8_t* dst,
                                       int count, RleFault* fault);
  // The same bytes, end and faults, without a branch on the kind of each code: faster where
  // runs and literals follow each other unpredictably (real pictures), slower where the
  // branch predictor knows the pattern (smooth, synthetic ones). RgbeDecoder picks by timing.
  const uint8_t* (*expand_rle_channel_branch_free)(const uint8_t* src, const uint8_t* end,
                                                   uint8_t* dst, int count, RleFault* fault);

  // Copies 4-byte pixels from src to dst until the first old-RLE repeat marker (1, 1, 1, n)
  // or `count` pixels; returns how many pixels were copied (the marker is not).
  int (*copy_until_repeat_marker)(const uint8_t* src, uint8_t* dst, int count);

  // Interleaves four planes of `count` bytes into RGBE pixels.
  void (*interleave_planes)(const uint8_t* r, const uint8_t* g, const uint8_t* b, const uint8_t* e,
                            uint8_t* dst, int count);
  // The same into rows of a frame that is read later, by another stage: where dst is aligned,
  // by streaming stores, which write whole lines to memory without reading them into the cache
  // first (a 1080p frame is 8.3 MB, more than the caches keep for the next stage anyway). They
  // are weakly ordered: call fence_streaming_stores() before another thread may read dst.
  void (*interleave_planes_streaming)(const uint8_t* r, const uint8_t* g, const uint8_t* b,
                                      const uint8_t* e, uint8_t* dst, int count);

  // Converts `count` RGBE pixels to float RGB (3 floats a pixel).
  void (*rgbe_to_float)(const uint8_t* src, float* dst, int count, const RgbeToFloatParams& params);
};

const RgbeKernels& rgbe_kernels(KernelIsa isa);

// Orders earlier streaming stores before any later store (sfence), such as the one that hands
// a frame to another thread.
inline void fence_streaming_stores() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_sfence();
#endif
}

// 2^(E - 136) for the scalar specification, exact (2^-135 is above float's 2^-149).
float rgbe_exponent_scale(int e);

}  // namespace hdrcast
