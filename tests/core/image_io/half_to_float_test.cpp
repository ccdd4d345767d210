// Half to float: the scalar conversion against Imath's for every one of the 65 536 halves, and
// each kernel this CPU runs against the scalar one, bit for bit.
#include "image_io/half_to_float.h"

#include <Imath/half.h>
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace hdrcast {
namespace {

uint32_t bits_of(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

std::vector<uint16_t> every_half() {
  std::vector<uint16_t> all(65536);
  for (size_t i = 0; i < all.size(); ++i) all[i] = uint16_t(i);
  return all;
}

}  // namespace

TEST(HalfToFloat, TheScalarConversionIsImathsWithNaNsQuiet) {
  for (uint32_t h = 0; h < 65536; ++h) {
    Imath::half imath;
    imath.setBits(uint16_t(h));
    uint32_t want = bits_of(float(imath));
    if (imath.isNan()) want |= 0x400000u;
    ASSERT_EQ(bits_of(half_to_float(uint16_t(h))), want) << "half 0x" << std::hex << h;
  }
}

TEST(HalfToFloat, EveryKernelGivesTheScalarBitsForEveryHalf) {
  const std::vector<uint16_t> all = every_half();
  std::vector<float> want(all.size());
  half_row_to_float_scalar(all.data(), want.data(), all.size());
  for (const KernelIsa isa : supported_kernel_isas()) {
    const HalfRowKernel kernel = half_row_kernel(isa);
    // Every length up to 40 from every start shifts the halves across the vector and tail.
    for (size_t start = 0; start < 3; ++start)
      for (size_t n = 0; n <= 40; ++n) {
        std::vector<float> got(n + 1, -7.0f);
        kernel(all.data() + 1000 + start, got.data(), n);
        for (size_t i = 0; i < n; ++i)
          ASSERT_EQ(bits_of(got[i]), bits_of(want[1000 + start + i])) << to_string(isa);
        ASSERT_EQ(got[n], -7.0f) << to_string(isa) << ": wrote past the row";
      }
    std::vector<float> got(all.size());
    kernel(all.data(), got.data(), all.size());
    for (size_t i = 0; i < all.size(); ++i)
      ASSERT_EQ(bits_of(got[i]), bits_of(want[i])) << to_string(isa) << " half 0x" << std::hex << i;
  }
}

TEST(HalfToFloat, AvxKernelsUseF16cAndTheOthersTheScalarConversion) {
  EXPECT_EQ(half_row_kernel(KernelIsa::scalar), &half_row_to_float_scalar);
  EXPECT_EQ(half_row_kernel(KernelIsa::sse2), &half_row_to_float_scalar);
  if (cpu_supports(KernelIsa::avx2) && cpu_has_f16c()) {
    EXPECT_EQ(half_row_kernel(KernelIsa::avx2), &half_row_to_float_f16c);
  }
}

}  // namespace hdrcast
