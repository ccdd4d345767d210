// The RGBE decoder's SIMD kernels, written once over a lane type (simd/lanes_*.h): runs and
// literals stored 128 bytes at a time, the old-RLE marker search, the planes interleaved into
// pixels, and RGBE pixels to exact floats. Included by the SIMD kernel files only (the scalar
// file is the specification, kernels_scalar.cpp); in the ISA's namespace (simd/isa_namespace.h).
#pragma once

#include <cstring>

#include "rgbe/kernels_internal.h"
#include "simd/isa_namespace.h"
#include "simd/lane_byte.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

// A code covers at most 128 bytes, so every run and literal stores exactly 128: the same
// stores each time, and no trip count for the branch predictor to miss. dst has room for that
// (count + kRleStoreSlack); near the end of the input, literals copy exactly.
template <class V>
struct Store128 {
  static constexpr int kBytes = 4 * V::width;
  static constexpr int kStores = 128 / kBytes;
  static void run(uint8_t* d, uint8_t v, int) {
    const auto fill = V::splat_byte(v);
    for (int k = 0; k < kStores; ++k) V::store_bytes(d + k * kBytes, fill);
  }
  static void literal(uint8_t* d, const uint8_t* s, int n, const uint8_t* end) {
    if (end - s >= 128) {
      for (int k = 0; k < kStores; ++k)
        V::store_bytes(d + k * kBytes, V::load_bytes(s + k * kBytes));
    } else {
      std::memcpy(d, s, size_t(n));
    }
  }
  // The next byte 128 times (run = 1) or the 128 bytes from s (run = 0), by a select.
  static void run_or_literal(uint8_t* d, const uint8_t* s, unsigned run) {
    const auto fill = V::splat_byte(s[0]);
    const auto is_run = V::splat_byte(uint8_t(-int(run)));
    for (int k = 0; k < kStores; ++k)
      V::store_bytes(d + k * kBytes, V::select_bytes(is_run, fill, V::load_bytes(s + k * kBytes)));
  }
};

template <class V>
const uint8_t* expand_rle_channel_of(const uint8_t* src, const uint8_t* end, uint8_t* dst,
                                     int count, RleFault* fault) {
  return expand_rle_channel_with<Store128<V>>(src, end, dst, count, fault);
}

template <class V>
const uint8_t* expand_rle_channel_branch_free_of(const uint8_t* src, const uint8_t* end,
                                                 uint8_t* dst, int count, RleFault* fault) {
  return expand_rle_channel_with<Store128<V>, true>(src, end, dst, count, fault);
}

// Copies pixels up to the first old-RLE repeat marker (R = G = B = 1), V::width at a time: a
// nibble of the byte mask is one pixel, and R, G, B equal to 1 make it 0b0111.
template <class V>
int copy_until_repeat_marker_of(const uint8_t* src, uint8_t* dst, int count) {
  constexpr uint32_t kNibbles = 4 * V::width == 32 ? ~0u : (1u << (4 * V::width)) - 1;
  constexpr uint32_t kRgb = 0x77777777u & kNibbles, kOne = 0x11111111u & kNibbles,
                     kHigh = 0x88888888u & kNibbles;
  const auto ones = V::splat_byte(1);
  int i = 0;
  for (; i + V::width <= count; i += V::width) {
    const auto v = V::load_bytes(src + 4 * i);
    const uint32_t hit = ((V::equal_byte_bits(v, ones) & kRgb) + kOne) & kHigh;
    if (hit != 0) {
      const int first = __builtin_ctz(hit) / 4;
      std::memcpy(dst + 4 * i, src + 4 * i, size_t(first) * 4);
      return i + first;
    }
    V::store_bytes(dst + 4 * i, v);
  }
  return copy_until_repeat_marker_from(src, dst, i, count);
}

// Streaming: stores that go to memory without first reading the line into the cache, where dst
// is aligned to a vector (a frame row); the caller fences before other threads read it.
template <class V, bool Streaming>
void interleave_planes_of(const uint8_t* r, const uint8_t* g, const uint8_t* b, const uint8_t* e,
                          uint8_t* dst, int count) {
  constexpr int kBytes = 4 * V::width;
  int i = 0;
  for (; i + kBytes <= count; i += kBytes) {
    typename V::I out[4];
    V::interleave_bytes(V::load_bytes(r + i), V::load_bytes(g + i), V::load_bytes(b + i),
                        V::load_bytes(e + i), out);
    for (int k = 0; k < 4; ++k) {
      if constexpr (Streaming) {
        V::stream_bytes(dst + 4 * i + k * kBytes, out[k]);
      } else {
        V::store_bytes(dst + 4 * i + k * kBytes, out[k]);
      }
    }
  }
  interleave_planes_from(r, g, b, e, dst, i, count);
}

// RGBE pixels to float RGB, exactly: (m + offset) * 2^(E - 136), times the scale when there is
// one. A group holding an exponent whose scale is subnormal takes the specification's route.
template <class V>
void rgbe_to_float_of(const uint8_t* src, float* dst, int count, const RgbeToFloatParams& p) {
  const auto zero = V::seti(0);
  const auto smallest = V::seti(kSmallestNormalExponentByte);
  const auto exponent_offset = V::seti(127 - kRgbeExponentBias);
  const auto offset = V::set(p.mantissa_offset);
  const typename V::F scale[3] = {V::set(p.scale[0]), V::set(p.scale[1]), V::set(p.scale[2])};
  int i = 0;
  for (; i + V::width <= count; i += V::width) {
    const auto px = V::load_rgbe(src + 4 * i);
    const auto e = V::srl(px, 24);
    const auto e_zero = V::eqi(e, zero);
    if (V::any(V::andnot_m(e_zero, V::lti(e, smallest)))) {
      for (int k = 0; k < V::width; ++k)
        rgbe_pixel_to_float(src + 4 * (i + k), dst + 3 * (i + k), p);
      continue;
    }
    // 2^(E - 136) from its exponent bits; 0 where E = 0.
    const auto f =
        V::select(e_zero, V::set(0.0f), V::from_bits(V::sll(V::addi(e, exponent_offset), 23)));
    typename V::F ch[3];
    for (int c = 0; c < 3; ++c) {
      ch[c] = V::mul(V::add(V::to_float(byte_of_lanes<V>(px, c)), offset), f);  // exact
      if (p.scaled) ch[c] = V::mul(ch[c], scale[c]);
    }
    V::store_rgb(dst + 3 * i, ch[0], ch[1], ch[2]);
  }
  rgbe_to_float_from(src, dst, i, count, p);
}

template <class V>
RgbeKernels rgbe_kernels_of(KernelIsa isa) {
  return RgbeKernels{isa,
                     expand_rle_channel_of<V>,
                     expand_rle_channel_branch_free_of<V>,
                     copy_until_repeat_marker_of<V>,
                     interleave_planes_of<V, false>,
                     interleave_streaming_where_aligned<4 * V::width, interleave_planes_of<V, true>,
                                                        interleave_planes_of<V, false>>,
                     rgbe_to_float_of<V>};
}

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
