// Scalar RGBE kernels: the specification every SIMD kernel must match bit for bit.
#include <cmath>
#include <cstring>

#include "rgbe/kernels.h"
#include "rgbe/kernels_internal.h"

namespace hdrcast {

float rgbe_exponent_scale(int e) {
  return std::ldexp(1.0f, e - kRgbeExponentBias);
}

namespace rgbe_scalar {

struct ByteStore {
  static void run(uint8_t* d, uint8_t v, int n) { std::memset(d, v, size_t(n)); }
  static void literal(uint8_t* d, const uint8_t* s, int n, const uint8_t*) {
    std::memcpy(d, s, size_t(n));
  }
};

const uint8_t* expand_rle_channel(const uint8_t* src, const uint8_t* end, uint8_t* dst, int count,
                                  RleFault* fault) {
  return expand_rle_channel_with<ByteStore>(src, end, dst, count, fault);
}

int copy_until_repeat_marker(const uint8_t* src, uint8_t* dst, int count) {
  return copy_until_repeat_marker_from(src, dst, 0, count);
}

void interleave_planes(const uint8_t* r, const uint8_t* g, const uint8_t* b, const uint8_t* e,
                       uint8_t* dst, int count) {
  interleave_planes_from(r, g, b, e, dst, 0, count);
}

void rgbe_to_float(const uint8_t* src, float* dst, int count, const RgbeToFloatParams& p) {
  rgbe_to_float_from(src, dst, 0, count, p);
}

}  // namespace rgbe_scalar

namespace rgbe_scalar {
const RgbeKernels& kernels() {
  static const RgbeKernels k{
      KernelIsa::scalar, expand_rle_channel, expand_rle_channel, copy_until_repeat_marker,
      interleave_planes, interleave_planes,  rgbe_to_float};
  return k;
}
}  // namespace rgbe_scalar

}  // namespace hdrcast
