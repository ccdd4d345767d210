// The brightness change's percentiles and its share explained by the input.
#include "stability/brightness_change.h"

#include <gtest/gtest.h>

#include <random>

namespace hdrcast {
namespace {

TEST(BrightnessChange, StillOutputHasNoChange) {
  BrightnessChange b;
  for (int i = 0; i < 100; ++i) b.add(std::sin(i * 0.1), -2.0);
  const auto s = b.summary();
  EXPECT_EQ(s.steps, 99);
  EXPECT_EQ(s.p50, 0.0);
  EXPECT_EQ(s.p99, 0.0);
  EXPECT_EQ(s.max, 0.0);
  EXPECT_EQ(s.explained, 0.0);
  EXPECT_GT(s.input_max, 0.09);
}

TEST(BrightnessChange, OutputFollowingTheInputIsExplained) {
  BrightnessChange b;
  for (int i = 0; i < 200; ++i) b.add(3 * std::sin(i * 0.05), 1 + 0.5 * 3 * std::sin(i * 0.05));
  const auto s = b.summary();
  EXPECT_NEAR(s.explained, 1.0, 1e-12);
  EXPECT_NEAR(s.gain, 0.5, 1e-12);
  // The largest step: 1.5 * (sin change per 0.05 rad) <= 0.075 stops.
  EXPECT_LE(s.max, 0.075 + 1e-12);
  EXPECT_GT(s.max, 0.07);
  // Percentiles are the lower edges of log bins: at most 2.3 % below the true value.
  EXPECT_LE(s.p99, s.max);
  EXPECT_GE(s.p99, s.max * 0.9);
}

TEST(BrightnessChange, FlickerOfItsOwnIsNotExplained) {
  BrightnessChange b;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.1);
  for (int i = 0; i < 5000; ++i) b.add(0.01 * i, n(rng));
  const auto s = b.summary();
  EXPECT_LT(s.explained, 0.01);
  // |difference of two N(0, 0.1)|: median 0.1 * sqrt(2) * 0.674 = 0.095.
  EXPECT_NEAR(s.p50, 0.095, 0.01);
}

TEST(BrightnessChange, NonfiniteFramesBreakTheChain) {
  BrightnessChange b;
  b.add(0, 0);
  b.add(NAN, 5);
  b.add(0, 10);  // no step across the gap
  b.add(0, 10.5);
  const auto s = b.summary();
  EXPECT_EQ(s.steps, 1);
  EXPECT_DOUBLE_EQ(s.max, 0.5);
}

}  // namespace
}  // namespace hdrcast
