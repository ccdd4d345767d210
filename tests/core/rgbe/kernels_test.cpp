// Every SIMD RGBE kernel against the scalar specification: all values, tails, misalignment, faults.
#include "rgbe/kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "support/test_support.h"

namespace hdrcast {
namespace {

class RgbeKernelTest : public ::testing::TestWithParam<KernelIsa> {
 protected:
  const RgbeKernels& simd() const { return rgbe_kernels(GetParam()); }
  const RgbeKernels& spec() const { return rgbe_kernels(KernelIsa::scalar); }
};

std::string bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return std::to_string(f) + " (0x" + [&] {
    char b[9];
    std::snprintf(b, sizeof b, "%08x", u);
    return std::string(b);
  }() + ")";
}

void expect_same_floats(const float* a, const float* b, size_t n, const uint8_t* src) {
  for (size_t i = 0; i < n; ++i) {
    if (std::memcmp(&a[i], &b[i], 4) != 0) {
      const uint8_t* p = src + 4 * (i / 3);
      FAIL() << "float " << i << " of pixel (" << int(p[0]) << "," << int(p[1]) << "," << int(p[2])
             << "," << int(p[3]) << "): kernel " << bits(a[i]) << ", scalar " << bits(b[i]);
    }
  }
}

TEST_P(RgbeKernelTest, EveryMantissaAndExponentConvertsBitIdentically) {
  // All 256 x 256 (m, E) pairs, in each channel position, both conventions, scaled or not.
  std::vector<uint8_t> src(256 * 256 * 4);
  for (int e = 0; e < 256; ++e)
    for (int m = 0; m < 256; ++m) {
      uint8_t* p = &src[4 * size_t(e * 256 + m)];
      p[0] = uint8_t(m);
      p[1] = uint8_t(255 - m);
      p[2] = uint8_t(m * 7);
      p[3] = uint8_t(e);
    }
  const size_t n = 256 * 256;
  for (float offset : {0.5f, 0.0f})
    for (bool scaled : {false, true}) {
      RgbeToFloatParams p;
      p.mantissa_offset = offset;
      p.scaled = scaled;
      if (scaled) {
        p.scale[0] = 0.25f;
        p.scale[1] = 1.0f / 3.0f;
        p.scale[2] = 7.5f;
      }
      std::vector<float> a(n * 3), b(n * 3);
      simd().rgbe_to_float(src.data(), a.data(), int(n), p);
      spec().rgbe_to_float(src.data(), b.data(), int(n), p);
      SCOPED_TRACE(testing::Message() << "offset " << offset << " scaled " << scaled);
      expect_same_floats(a.data(), b.data(), a.size(), src.data());
    }
}

TEST_P(RgbeKernelTest, ScalarSpecificationIsTheExactValue) {
  // The specification itself against double arithmetic, subnormal results included.
  RgbeToFloatParams p;
  for (int e = 1; e < 256; ++e)
    for (int m = 0; m < 256; m += 5) {
      const uint8_t px[4] = {uint8_t(m), 0, 255, uint8_t(e)};
      float out[3];
      spec().rgbe_to_float(px, out, 1, p);
      EXPECT_EQ(double(out[0]), std::ldexp((m + 0.5) / 256.0, e - 128)) << "m " << m << " E " << e;
    }
  const uint8_t black[4] = {200, 100, 50, 0};
  float out[3];
  spec().rgbe_to_float(black, out, 1, p);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_FALSE(std::signbit(out[0]));
}

TEST_P(RgbeKernelTest, TailsAndMisalignedPointersConvertBitIdentically) {
  std::mt19937 rng(11);
  std::vector<uint8_t> buffer(4 * 80 + 16);
  for (auto& b : buffer) b = uint8_t(rng());
  for (size_t i = 0; i + 4 <= buffer.size(); i += 4)
    if (rng() % 5 == 0) buffer[i + 3] = uint8_t(rng() % 12);  // some subnormal and black pixels
  RgbeToFloatParams p;
  for (int misalign = 0; misalign < 4; ++misalign)
    for (int count = 0; count <= 67; ++count) {
      std::vector<float> a(3 * 80 + 8, -1.0f), b(3 * 80 + 8, -1.0f);
      const uint8_t* src = buffer.data() + misalign;
      simd().rgbe_to_float(src, a.data() + misalign, count, p);
      spec().rgbe_to_float(src, b.data() + misalign, count, p);
      SCOPED_TRACE(testing::Message() << "count " << count << " misalign " << misalign);
      expect_same_floats(a.data(), b.data(), a.size(), buffer.data());  // also: nothing past count
    }
}

// Both interleaves, the streaming one on aligned rows (its streaming stores) and misaligned ones.
TEST_P(RgbeKernelTest, InterleaveMatchesForEveryTailLength) {
  std::mt19937 rng(5);
  std::vector<uint8_t> planes(4 * 100);
  for (auto& b : planes) b = uint8_t(rng());
  alignas(64) uint8_t a[4 * 100 + 64], b[4 * 100 + 64];
  for (const bool streaming : {false, true})
    for (int misalign : {0, 1, 2, 16, 32})
      for (int count = 0; count <= 99; ++count) {
        std::fill(std::begin(a), std::end(a), 0xAA);
        std::fill(std::begin(b), std::end(b), 0xAA);
        const uint8_t* r = planes.data() + misalign % 3;
        const int e = 300 - misalign % 3;
        (streaming ? simd().interleave_planes_streaming : simd().interleave_planes)(
            r, r + 100, r + 200, r + e, a + misalign, count);
        fence_streaming_stores();
        spec().interleave_planes(r, r + 100, r + 200, r + e, b + misalign, count);
        ASSERT_TRUE(std::equal(std::begin(a), std::end(a), std::begin(b)))
            << "count " << count << " misalign " << misalign << " streaming " << streaming;
      }
}

TEST_P(RgbeKernelTest, RepeatMarkerSearchStopsAtTheSamePixel) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 2000; ++trial) {
    const int count = int(rng() % 70);
    std::vector<uint8_t> src(4 * size_t(count) + 4);
    for (auto& b : src) b = uint8_t(rng() % 3);  // many bytes equal to 1, a few markers
    std::vector<uint8_t> a(src.size(), 0x55), b(src.size(), 0x55);
    const int na = simd().copy_until_repeat_marker(src.data(), a.data(), count);
    const int nb = spec().copy_until_repeat_marker(src.data(), b.data(), count);
    ASSERT_EQ(na, nb) << "trial " << trial;
    ASSERT_TRUE(std::equal(a.begin(), a.begin() + 4 * na, b.begin())) << "trial " << trial;
  }
}

// Random code streams, valid and broken, must give the same bytes, end pointer and fault, in
// both of a kernel's loops.
TEST_P(RgbeKernelTest, RleExpansionMatchesOnValidAndCorruptStreams) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20000; ++trial) {
    const int count = 1 + int(rng() % 300);
    std::vector<uint8_t> coded;
    int x = 0;
    while (x < count + 3 && coded.size() < 600) {
      const int kind = int(rng() % 10);
      if (kind < 4) {
        const int n = 1 + int(rng() % 127);
        coded.push_back(uint8_t(128 + n));
        coded.push_back(uint8_t(rng()));
        x += n;
      } else if (kind < 9) {
        const int n = 1 + int(rng() % 128);
        coded.push_back(uint8_t(n));
        for (int k = 0; k < n; ++k) coded.push_back(uint8_t(rng()));
        x += n;
      } else {
        coded.push_back(0);  // corrupt
      }
      if (rng() % 3 == 0 && x >= count) break;
    }
    // Often more bytes after it, as the next channel in a file: the kernels' branch-free loop
    // (which needs 129 bytes of input from a code on) then meets the last code and the faults.
    if (rng() % 2 == 0) {
      const int more = int(rng() % 300);
      for (int k = 0; k < more; ++k) coded.push_back(uint8_t(rng()));
    }
    // Sometimes cut the stream short, at any byte.
    if (rng() % 4 == 0 && !coded.empty()) coded.resize(rng() % coded.size());
    const uint8_t* end = coded.data() + coded.size();
    std::vector<uint8_t> b(size_t(count) + kRleStoreSlack, 0);
    RleFault fb;
    const uint8_t* rb = spec().expand_rle_channel(coded.data(), end, b.data(), count, &fb);
    // Both loops of the kernel (the decoder times them and takes the faster).
    for (const auto expand : {simd().expand_rle_channel, simd().expand_rle_channel_branch_free}) {
      std::vector<uint8_t> a(size_t(count) + kRleStoreSlack, 0);
      RleFault fa;
      const uint8_t* ra = expand(coded.data(), end, a.data(), count, &fa);
      ASSERT_EQ(ra, rb) << "trial " << trial;
      if (rb == nullptr) {
        ASSERT_EQ(int(fa.kind), int(fb.kind)) << "trial " << trial;
        ASSERT_EQ(fa.position, fb.position);
        ASSERT_EQ(fa.count, fb.count);
        ASSERT_EQ(fa.offset, fb.offset);
      } else {
        ASSERT_TRUE(std::equal(a.begin(), a.begin() + count, b.begin())) << "trial " << trial;
      }
    }
  }
}

std::vector<KernelIsa> simd_isas() {
  std::vector<KernelIsa> out;
  for (KernelIsa isa : supported_kernel_isas()) out.push_back(isa);  // scalar too: a self-check
  return out;
}

INSTANTIATE_TEST_SUITE_P(Isa, RgbeKernelTest, ::testing::ValuesIn(simd_isas()),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

}  // namespace
}  // namespace hdrcast
