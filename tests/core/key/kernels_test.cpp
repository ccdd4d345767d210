// Every SIMD key kernel against the scalar specification, and the specification against double.
#include "key/kernels.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>

#include "rgbe/encode.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

class KeyKernelTest : public ::testing::TestWithParam<KernelIsa> {
 protected:
  const KeyKernels& simd() const { return key_kernels(GetParam()); }
  const KeyKernels& spec() const { return key_kernels(KernelIsa::scalar); }
};

// Pixels across the whole float range, with NaN, Inf, negatives, zeros and subnormals mixed in.
std::vector<float> hostile_pixels(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> e(-140, 127), u(0, 1);
  std::vector<float> v(n * 3);
  const float specials[] = {0.0f, -0.0f, -1.0f, NAN, INFINITY, -INFINITY, FLT_MAX, 1e-45f, FLT_MIN};
  for (auto& x : v) x = rng() % 13 == 0 ? specials[rng() % 9] : float(u(rng) * std::exp2(e(rng)));
  return v;
}

TEST_P(KeyKernelTest, Log2OfEveryPixelIsBitIdentical) {
  for (bool fast : {false, true}) {
    KeyLumParams p;
    p.fast = fast;
    for (int count : {0, 1, 3, 4, 7, 8, 9, 15, 16, 17, 63, 1000}) {
      const auto px = hostile_pixels(size_t(count), uint32_t(count));
      std::vector<float> a(size_t(count) + 1, -7.0f), b(size_t(count) + 1, -7.0f);
      simd().log2_float(px.data(), count, p, a.data());
      spec().log2_float(px.data(), count, p, b.data());
      for (int i = 0; i <= count; ++i)
        ASSERT_EQ(0, std::memcmp(&a[size_t(i)], &b[size_t(i)], 4))
            << "pixel " << i << " of " << count << ": (" << px[3 * size_t(i) % px.size()]
            << ", ...) kernel " << a[size_t(i)] << " scalar " << b[size_t(i)]
            << (fast ? " fast" : "");
      for (int i = 0; i < count; ++i) ASSERT_TRUE(std::isfinite(a[size_t(i)]));
    }
  }
}

TEST_P(KeyKernelTest, SumsAgreeWithTheSpecificationForEveryStep) {
  KeyLumParams p;
  const auto px = hostile_pixels(4000, 3);
  for (int step : {1, 2, 3, 4, 8})
    for (int count : {1, 7, 8, 33, 4000 / step}) {
      const double a = simd().sum_log2_float(px.data(), count, step, p);
      const double b = spec().sum_log2_float(px.data(), count, step, p);
      ASSERT_EQ(a, b) << "step " << step << " count " << count;  // fixed-point sums
    }
}

TEST_P(KeyKernelTest, RgbeSumsAgreeWithTheSpecificationIncludingBlackAndTinyExponents) {
  std::mt19937 rng(17);
  std::vector<uint8_t> px(4 * 3000);
  for (auto& b : px) b = uint8_t(rng());
  for (size_t i = 0; i < 3000; i += 5) px[4 * i + 3] = uint8_t(rng() % 12);  // black and E < 9
  for (float offset : {0.5f, 0.0f}) {
    KeyRgbeParams p;
    p.mantissa_offset = offset;
    p.weights[1] = 0.5f;  // as if COLORCORR were folded in
    for (int step : {1, 2, 3})
      for (int count : {5, 8, 9, 33, 3000 / step - 1}) {
        const double a = simd().sum_log2_rgbe(px.data(), count, step, p);
        const double b = spec().sum_log2_rgbe(px.data(), count, step, p);
        ASSERT_EQ(a, b) << "step " << step << " count " << count;
      }
  }
}

// Every second pixel of a row of odd width, in a buffer that ends at the last pixel: the
// paired loads of the even-pixel path may not read past it (ASan checks), and every count
// from one to several vectors agrees with the specification.
TEST_P(KeyKernelTest, EverySecondRgbePixelOfOddRowsReadsNothingPastTheRow) {
  std::mt19937 rng(29);
  KeyRgbeParams p;
  for (int count = 1; count <= 80; ++count) {
    std::vector<uint8_t> px(4 * size_t(2 * count - 1));
    for (auto& b : px) b = uint8_t(rng());
    const double a = simd().sum_log2_rgbe(px.data(), count, 2, p);
    const double b = spec().sum_log2_rgbe(px.data(), count, 2, p);
    ASSERT_EQ(a, b) << "count " << count;
  }
}

// The luminance is not clamped to FLT_MAX: +Inf must still give log2(FLT_MAX) as rounded to
// float (128), on every kernel, or one overflowed pixel would move the key by its own amount.
TEST_P(KeyKernelTest, InfiniteLuminanceCountsAsTheLargestFloat) {
  KeyLumParams p;
  for (bool fast : {false, true}) {
    p.fast = fast;
    std::vector<float> inf(3 * 32, INFINITY), largest(3 * 32, FLT_MAX);
    std::vector<float> a(32), b(32);
    simd().log2_float(inf.data(), 32, p, a.data());
    simd().log2_float(largest.data(), 32, p, b.data());  // luminance FLT_MAX: weights sum to 1
    for (int i = 0; i < 32; ++i) {
      ASSERT_EQ(a[size_t(i)], b[size_t(i)]) << i << (fast ? " fast" : "");
      ASSERT_NEAR(a[size_t(i)], 128.0f, 1e-5f);
    }
    // The sums are in units of 2^-24 (key/body.h): log2(FLT_MAX) is 128 less 8.6e-8 there.
    EXPECT_NEAR(simd().sum_log2_float(inf.data(), 32, 1, p), 32 * 128.0, 32 * 0x1p-24);
    EXPECT_NEAR(simd().sum_log2_float(largest.data(), 32, 1, p), 32 * 128.0, 32 * 0x1p-24);
  }
}

// The sums take one log2 for a group of eight samples (key/body.h): every sample of a row, in
// its whole blocks and after them, counts once. Against log2 in double of each sample's
// delta + L: a sample missed or counted twice moves the sum by about its log2 (here 1 to 12).
TEST_P(KeyKernelTest, GroupedSumsCountEverySampleOnceForEveryCountAndStep) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  std::vector<float> px(3 * 4000);
  for (auto& x : px) x = u(rng) * std::exp2(float(rng() % 12) - 11.0f);
  std::vector<uint8_t> rgbe(4 * 4000);
  for (size_t i = 0; i < rgbe.size(); ++i) rgbe[i] = uint8_t(i % 4 == 3 ? 118 + rng() % 20 : rng());
  const KeyLumParams p;
  const KeyRgbeParams q;
  for (int step : {1, 2, 3})
    for (int count : {127, 128, 129, 255, 256, 300, 1920 / step, 4000 / step - 1}) {
      double want = 0, want_rgbe = 0;
      for (int i = 0; i < count; ++i) {
        const float* c = &px[3 * size_t(i) * size_t(step)];
        const double l = double(p.weights[0]) * double(c[0]) + double(p.weights[1]) * double(c[1]) +
                         double(p.weights[2]) * double(c[2]);
        want += std::log2(double(p.delta) + l);
        const uint8_t* e = &rgbe[4 * size_t(i) * size_t(step)];
        const double lm = double(q.weights[0]) * (e[0] + 0.5) +
                          double(q.weights[1]) * (e[1] + 0.5) + double(q.weights[2]) * (e[2] + 0.5);
        want_rgbe += std::log2(double(q.delta) + lm * std::exp2(double(e[3]) - 136));
      }
      EXPECT_NEAR(simd().sum_log2_float(px.data(), count, step, p), want, count * 3e-7)
          << "step " << step << " count " << count;
      EXPECT_NEAR(simd().sum_log2_rgbe(rgbe.data(), count, step, q), want_rgbe, count * 3e-7)
          << "RGBE, step " << step << " count " << count;
    }
}

INSTANTIATE_TEST_SUITE_P(Isa, KeyKernelTest, ::testing::ValuesIn(supported_kernel_isas()),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

// The specification's own error: log2 of a value against std::log2 in double.
TEST(KeySpecification, Log2SeriesErrorIsWithinItsStatedBound) {
  const KeyKernels& k = key_kernels(KernelIsa::scalar);
  double worst_exact = 0, worst_fast = 0;
  for (double x = 1e-20; x < 3e38; x *= 1.0137) {
    const float px[3] = {float(x), float(x), float(x)};  // luminance = x (weights sum to 1)
    for (bool fast : {false, true}) {
      KeyLumParams p;
      p.delta = 0;
      p.weights[0] = 1;
      p.weights[1] = 0;
      p.weights[2] = 0;
      p.fast = fast;
      float out;
      k.log2_float(px, 1, p, &out);
      const double err = std::abs(double(out) - std::log2(double(float(x))));
      (fast ? worst_fast : worst_exact) = std::max(fast ? worst_fast : worst_exact, err);
    }
  }
  EXPECT_LT(worst_exact, 1.6e-5);  // float rounding of e + p near |log2| = 127: half an ulp of 128
  EXPECT_LT(worst_fast, 1.0e-4);   // the two-term series: about 8.6e-5 at the range ends
  // Near 1 (|log2| small), where absolute float rounding is small too, the series dominates.
  double near_one = 0;
  for (double x = 0.5; x < 2.0; x += 1e-4) {
    const float px[3] = {float(x), 0, 0};
    KeyLumParams p;
    p.delta = 0;
    p.weights[0] = 1;
    float out;
    k.log2_float(px, 1, p, &out);
    near_one = std::max(near_one, std::abs(double(out) - std::log2(double(float(x)))));
  }
  EXPECT_LT(near_one, 3e-7);
}

}  // namespace
}  // namespace hdrcast
