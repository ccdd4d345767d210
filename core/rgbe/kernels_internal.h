// Shared between the RGBE kernel files only: the per-pixel specification and the SIMD tables.
#pragma once

#include <cstdint>

#include "rgbe/kernels.h"
#include "simd/isa_namespace.h"

namespace hdrcast {
// Everything up to the kernel tables is compiled into each kernel file for its own ISA
// (simd/isa_namespace.h): an AVX2-compiled copy never stands in for the scalar file's.
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

inline bool is_repeat_marker(const uint8_t* p) {
  return p[0] == 1 && p[1] == 1 && p[2] == 1;
}

// One pixel, the specification: exact value, then the optional per-channel scale.
inline void rgbe_pixel_to_float(const uint8_t* px, float* out, const RgbeToFloatParams& p) {
  const int e = px[3];
  const float f = e == 0 ? 0.0f : rgbe_exponent_scale(e);
  for (int c = 0; c < 3; ++c) {
    float v = (float(px[c]) + p.mantissa_offset) * f;  // both steps exact
    if (p.scaled) v *= p.scale[c];
    out[c] = v;
  }
}

// The scalar loops from pixel `i` on: the whole scalar kernels, and every SIMD kernel's tail.
inline int copy_until_repeat_marker_from(const uint8_t* src, uint8_t* dst, int i, int count) {
  for (; i < count; ++i) {
    const uint8_t* p = src + 4 * i;
    if (is_repeat_marker(p)) break;
    for (int k = 0; k < 4; ++k) dst[4 * i + k] = p[k];
  }
  return i;
}
inline void interleave_planes_from(const uint8_t* r, const uint8_t* g, const uint8_t* b,
                                   const uint8_t* e, uint8_t* dst, int i, int count) {
  for (; i < count; ++i) {
    dst[4 * i + 0] = r[i];
    dst[4 * i + 1] = g[i];
    dst[4 * i + 2] = b[i];
    dst[4 * i + 3] = e[i];
  }
}
// RgbeKernels::interleave_planes_streaming from a kernel file's two interleave loops: the
// streaming one where dst is aligned to Align bytes (a frame row), else the plain one.
using InterleaveFn = void (*)(const uint8_t*, const uint8_t*, const uint8_t*, const uint8_t*,
                              uint8_t*, int);
template <uintptr_t Align, InterleaveFn Streaming, InterleaveFn Plain>
void interleave_streaming_where_aligned(const uint8_t* r, const uint8_t* g, const uint8_t* b,
                                        const uint8_t* e, uint8_t* dst, int count) {
  const bool aligned = (reinterpret_cast<uintptr_t>(dst) & (Align - 1)) == 0;
  (aligned ? Streaming : Plain)(r, g, b, e, dst, count);
}
inline void rgbe_to_float_from(const uint8_t* src, float* dst, int i, int count,
                               const RgbeToFloatParams& p) {
  for (; i < count; ++i) rgbe_pixel_to_float(src + 4 * i, dst + 3 * i, p);
}

// Below this exponent byte 2^(E - 136) is subnormal, which the SIMD kernels cannot build
// from exponent bits; groups holding one take the specification's route.
constexpr int kSmallestNormalExponentByte = 10;

// New RLE (docs/design/reader.md): a code c > 128 is a run of c - 128 copies of the next
// byte; 1..128 is that many literal bytes; 0 is corrupt; no code may pass the end of the channel.
// The checks are the specification; Store says how a run or a literal reaches dst (see
// RgbeKernels). In the ISA's namespace, so each kernel file uses its own ISA's copy.

// With a Store that writes either kind of code by one blend (Store::run_or_literal), the
// leading codes that cannot fault (1..255, within the channel, 129 bytes of input from the
// code on) are expanded without a branch on their kind, and the next code's place is a select:
// real pictures alternate short runs and literals about at random (blender-data's forest at
// 1080p: 360,000 codes a frame, 59 % of them runs), so such a branch mispredicts often. The
// rest of the channel, and any fault, is the checked loop's.
template <class Store>
void expand_codes_that_cannot_fault(const uint8_t*& src, const uint8_t* end, uint8_t* dst, int& x,
                                    int count) {
  const uint8_t* s = src;
  int at = x;
  while (at < count && end - s >= 129) {
    // In integer steps, so that no compiler makes a branch of them: run is 1 for 129..255.
    const unsigned code = s[0];
    const unsigned run = (code + 127) >> 8;
    const unsigned n = code - (run << 7);
    // Code 0 makes n - 1 the largest unsigned: one test for both faults.
    if (__builtin_expect(n - 1 >= unsigned(count - at), 0)) break;
    Store::run_or_literal(dst + at, s + 1, run);
    s += code > 128 ? size_t(2) : size_t(code) + 1;  // a conditional move
    at += int(n);
  }
  src = s;
  x = at;
}

template <class Store, bool BranchFree = false>
const uint8_t* expand_rle_channel_with(const uint8_t* src, const uint8_t* end, uint8_t* dst,
                                       int count, RleFault* fault) {
  const uint8_t* const start = src;
  int x = 0;
  if constexpr (BranchFree) expand_codes_that_cannot_fault<Store>(src, end, dst, x, count);
  while (x < count) {
    if (src >= end) {
      *fault = {RleFault::Kind::truncated, x, 0, int(src - start)};
      return nullptr;
    }
    const int code = *src++;
    if (code > 128) {
      const int n = code - 128;
      if (n > count - x) {
        *fault = {RleFault::Kind::run_past_end, x, n, int(src - 1 - start)};
        return nullptr;
      }
      if (src >= end) {
        *fault = {RleFault::Kind::truncated, x, n, int(src - 1 - start)};
        return nullptr;
      }
      Store::run(dst + x, *src++, n);
      x += n;
    } else if (code == 0) {
      *fault = {RleFault::Kind::zero_count, x, 0, int(src - 1 - start)};
      return nullptr;
    } else {
      const int n = code;
      if (n > count - x) {
        *fault = {RleFault::Kind::literal_past_end, x, n, int(src - 1 - start)};
        return nullptr;
      }
      if (end - src < n) {
        *fault = {RleFault::Kind::truncated, x, n, int(src - 1 - start)};
        return nullptr;
      }
      Store::literal(dst + x, src, n, end);
      src += n;
      x += n;
    }
  }
  return src;
}
}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE

namespace rgbe_scalar {
const RgbeKernels& kernels();
}
namespace rgbe_sse2 {
const RgbeKernels& kernels();
}
namespace rgbe_avx2 {
const RgbeKernels& kernels();
}

}  // namespace hdrcast
