// The per-frame stability meter: the display mean, and the measures on frames that flicker or
// follow their input.
#include "stability/stability_meter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

constexpr float kWeights[3] = {0.2126f, 0.7152f, 0.0722f};

TEST(StabilityMeter, MeanLog2DisplayOfUniformPlanes) {
  std::vector<uint8_t> y(64 * 32, 255);
  DisplayFrame f{y.data(), nullptr, 64, 32};
  EXPECT_DOUBLE_EQ(mean_log2_display(f), 0.0);
  std::fill(y.begin(), y.end(), uint8_t(128));
  EXPECT_NEAR(mean_log2_display(f), 2.2 * std::log2(128.0 / 255), 1e-12);
  // Black counts as half a code, whatever else the frame holds.
  for (size_t i = 0; i < y.size(); ++i) y[i] = i % 2 ? 64 : 0;
  EXPECT_NEAR(mean_log2_display(f), 1.1 * (std::log2(64.0 / 255) + std::log2(0.5 / 255)), 1e-12);
  std::fill(y.begin(), y.end(), uint8_t(0));
  EXPECT_NEAR(mean_log2_display(f), 2.2 * std::log2(0.5 / 255), 1e-12);
}

TEST(StabilityMeter, MeanCodeIsMeanLumas) {
  Yuv420Image f;
  f.resize(33, 7);
  for (size_t i = 0; i < f.y.size(); ++i) f.y[i] = uint8_t(i * 37 + i / 5);
  EXPECT_DOUBLE_EQ(display_means({f.y.data(), nullptr, 33, 7}).mean_code, mean_luma(f));
  std::vector<uint8_t> rgbx(33 * 7 * 4);
  for (size_t i = 0; i < rgbx.size(); ++i) rgbx[i] = uint8_t(i * 11);
  EXPECT_DOUBLE_EQ(display_means({nullptr, rgbx.data(), 33, 7}).mean_code,
                   mean_luma_rgbx(rgbx.data(), 33, 7));
}

TEST(StabilityMeter, RgbxGivesTheSameMeanAsItsYPlane) {
  const int w = 37, h = 5;
  std::vector<uint8_t> rgbx(size_t(w * h) * 4), y(size_t(w * h));
  for (int i = 0; i < w * h; ++i) {
    uint8_t* p = rgbx.data() + 4 * i;
    p[0] = uint8_t(i * 7), p[1] = uint8_t(i * 3 + 40), p[2] = uint8_t(255 - i), p[3] = 255;
    y[size_t(i)] = uint8_t((19595 * p[0] + 38470 * p[1] + 7471 * p[2] + 32768) >> 16);
  }
  EXPECT_DOUBLE_EQ(mean_log2_display({nullptr, rgbx.data(), w, h}),
                   mean_log2_display({y.data(), nullptr, w, h}));
}

// A float frame of uniform luminance `l`, and an output plane of code `code`.
struct Frames {
  FloatImage in;
  std::vector<uint8_t> y;
  Frames(int w, int h, double l, int code) : y(size_t(w * h), uint8_t(code)) {
    in.resize(w, h);
    std::fill(in.rgb.begin(), in.rgb.end(), float(l));
  }
};

TEST(StabilityMeter, OutputFlickerOverAStillInputIsIncoherent) {
  StabilityMeter coherent(1e-4, kWeights, 16), flicker(1e-4, kWeights, 16);
  StabilityRow a, b;
  for (int f = 0; f < 30; ++f) {
    Frames still(64, 32, 1.0, 90), flashing(64, 32, 1.0, f % 4 == 0 ? 230 : 90);
    a = coherent.add(0.0, 1.0, {nullptr, {}, &still.in}, {still.y.data(), nullptr, 64, 32});
    b = flicker.add(0.0, 1.0, {nullptr, {}, &flashing.in}, {flashing.y.data(), nullptr, 64, 32});
  }
  EXPECT_EQ(coherent.global().windows(), 20u);
  EXPECT_EQ(a.incoherence, 0.0);
  EXPECT_GT(b.incoherence, 0.05);
  EXPECT_GT(flicker.global().mean(), 0.05);
  EXPECT_GT(flicker.local().mean(), 0.05);
  EXPECT_EQ(coherent.local().mean(), 0.0);
  EXPECT_GT(flicker.brightness().max, 2.9);  // 90 to 230 is 2.2 log2(230/90) = 2.98 stops
  EXPECT_EQ(coherent.brightness().max, 0.0);
  EXPECT_EQ(coherent.grid_step(), 4);  // 64 columns on a grid of 16
}

TEST(StabilityMeter, OutputFollowingItsInputIsCoherent) {
  StabilityMeter m(1e-4, kWeights, 16);
  for (int f = 0; f < 30; ++f) {
    const bool lit = f % 4 == 0;
    const double key = lit ? 8.0 : 1.0;
    Frames fr(64, 32, key, lit ? 200 : 110);
    m.add(std::log2(key), key, {nullptr, {}, &fr.in}, {fr.y.data(), nullptr, 64, 32});
  }
  EXPECT_LT(m.global().max(), 1e-9);
  EXPECT_LT(m.local().max(), 1e-9);
  EXPECT_GT(m.brightness().explained, 0.99);
}

}  // namespace
}  // namespace hdrcast
