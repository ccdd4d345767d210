// The adaptation's frequency response: damping grows with the rate, a fixed exposure has none.
#include "stability/frequency_response.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrcast {
namespace {

Scene scene_with(AdaptMode mode, double smoothing = 0.2) {
  Scene s;
  s.fps = 30;
  s.adaptation.mode = mode;
  s.adaptation.smoothing = smoothing;
  return s;
}

TEST(FrequencyResponse, FixedExposureHasNoModulation) {
  const auto r =
      frequency_response(scene_with(AdaptMode::none), 3.0, 0.03, standard_strobe_rates());
  ASSERT_EQ(r.size(), 4u);
  for (const auto& p : r) {
    EXPECT_TRUE(std::isinf(p.gain_db) && p.gain_db < 0) << p.hz;
    EXPECT_GT(p.key_stops, 4.0) << p.hz;
  }
  // A square wave of log2(100) stops peak to peak, 30 frames lit and 30 unlit at 0.5 Hz: its
  // fundamental is 4/pi of the half swing. (At 5 and 10 Hz the frames sample it unevenly.)
  EXPECT_NEAR(r[0].key_stops, 4 / M_PI * std::log2(100.0) / 2, 0.01);
}

TEST(FrequencyResponse, ExponentialAdaptationDampsFasterRatesMore) {
  const auto r = frequency_response(scene_with(AdaptMode::exp), 3.0, 0.03, standard_strobe_rates());
  ASSERT_EQ(r.size(), 4u);
  for (size_t i = 1; i < r.size(); ++i) EXPECT_LT(r[i].gain_db, r[i - 1].gain_db) << r[i].hz;
  EXPECT_LT(r[0].gain_db, 0.0);
  // Two first-order low-passes (0.2 s smoothing, then 0.8745 * ln 2 per second): at 10 Hz the
  // product of their gains is about (0.8 / 10) * (0.096 / 10), some -62 dB.
  EXPECT_LT(r[3].gain_db, -50.0);
  EXPECT_GT(r[3].gain_db, -75.0);
}

TEST(FrequencyResponse, SmoothingAddsDamping) {
  const auto with = frequency_response(scene_with(AdaptMode::exp, 0.2), 3.0, 0.03, {5.0});
  const auto without = frequency_response(scene_with(AdaptMode::exp, 0.0), 3.0, 0.03, {5.0});
  ASSERT_EQ(with.size(), 1u);
  ASSERT_EQ(without.size(), 1u);
  // A 0.2 s low-pass at 5 Hz: 1 / |1 + i 2 pi 5 0.2|, about -16 dB on the log key; some 10 dB
  // of it reach the exposure (the exp mode filters linear luminance).
  EXPECT_LT(with[0].gain_db, without[0].gain_db - 5);
}

TEST(FrequencyResponse, RatesAtOrPastNyquistAreLeftOut) {
  Scene s = scene_with(AdaptMode::exp);
  s.fps = 12;
  const auto r = frequency_response(s, 3.0, 0.03, standard_strobe_rates());
  ASSERT_EQ(r.size(), 3u);  // 10 Hz needs more than 20 fps
  EXPECT_EQ(r.back().hz, 5.0);
}

}  // namespace
}  // namespace hdrcast
