// Adaptation on stiff and extreme input: steps of 1e6, any time step, strobes, NaN, black, cuts.
#include "exposure/adaptation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrcast {
namespace {

AdaptationParams params(AdaptMode mode) {
  Scene s;
  s.adaptation.mode = mode;
  if (mode == AdaptMode::asym) {
    s.adaptation.speed_up = 3.0;
    s.adaptation.speed_down = 1.0;
  }
  return AdaptationParams::from_scene(s);
}

const AdaptMode kModes[] = {AdaptMode::exp, AdaptMode::asym, AdaptMode::clamp};

TEST(Adaptation, StepOf1e6SettlesMonotonicallyWithNoOvershootInEveryMode) {
  for (AdaptMode mode : kModes)
    for (bool up : {true, false}) {
      SCOPED_TRACE(std::string(to_string(mode)) + (up ? " up" : " down"));
      const double from = up ? 1.0 : 1e6, to = up ? 1e6 : 1.0;
      Adaptation a;
      a.advance(from, 0, params(mode));
      double prev = from;
      for (int i = 0; i < 30 * 120; ++i) {  // two minutes at 30 fps
        const double v = a.advance(to, 1.0 / 30, params(mode)).adapted;
        ASSERT_TRUE(up ? v >= prev : v <= prev) << "frame " << i << ": " << prev << " -> " << v;
        ASSERT_TRUE(up ? v <= to : v >= to) << "overshoot at frame " << i << ": " << v;
        prev = v;
      }
      EXPECT_NEAR(std::log2(prev / to), 0.0, 0.01) << "not settled after two minutes";
    }
}

TEST(Adaptation, AnyTimeStepHugeTinyOrZeroStaysBetweenStartAndTarget) {
  for (AdaptMode mode : kModes)
    for (double speed : {1e-3, 1.0, 1e3})
      for (double dt : {0.0, 1e-6, 1e-3, 1.0 / 30, 1.0, 10.0, 1e4}) {
        AdaptationParams p = params(mode);
        p.speed_up = p.speed_down = speed;
        p.smoothing = 0;
        Adaptation a;
        a.advance(1.0, 0, p);
        const double v = a.advance(1e6, dt, p).adapted;
        SCOPED_TRACE(testing::Message() << to_string(mode) << " speed " << speed << " dt " << dt);
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_GE(v, 1.0);
        ASSERT_LE(v, 1e6);
        if (dt == 0) {
          EXPECT_EQ(v, 1.0);
        }
        if (mode != AdaptMode::clamp && dt * speed >= 100) {
          EXPECT_NEAR(v / 1e6, 1.0, 1e-9);
        }
      }
}

TEST(Adaptation, OneLongStepEqualsManyShortOnes) {
  // Exact in time: with a held target, one step of 1 s lands where 30 steps of 1/30 s do.
  for (AdaptMode mode : kModes)
    for (bool smoothing : {false, true}) {
      AdaptationParams p = params(mode);
      if (!smoothing) p.smoothing = 0;
      Adaptation once, many;
      once.advance(0.01, 0, p);
      many.advance(0.01, 0, p);
      const double a = once.advance(1000, 1.0, p).adapted;
      double b = 0;
      for (int i = 0; i < 30; ++i) b = many.advance(1000, 1.0 / 30, p).adapted;
      // Both run the same 240 substeps of 1/240 s, smoothing or not.
      EXPECT_NEAR(std::log2(a / b), 0.0, 1e-9) << to_string(mode) << (smoothing ? " smoothed" : "");
    }
}

TEST(Adaptation, FrameRateDoesNotChangeTheCurve) {
  // 30 and 120 fps divide the 240 Hz clock: the same curve to rounding. 25 fps does not; the
  // difference is that of a zero-order hold over 1/250 s against 1/240 s.
  {
    Adaptation a30, a25;
    const AdaptationParams p = params(AdaptMode::exp);
    a30.advance(0.01, 0, p);
    a25.advance(0.01, 0, p);
    double a = 0, b = 0;
    for (int i = 0; i < 60; ++i) a = a30.advance(100, 1.0 / 30, p).adapted;
    for (int i = 0; i < 50; ++i) b = a25.advance(100, 1.0 / 25, p).adapted;
    EXPECT_NEAR(std::log2(a / b), 0.0, 0.01);
  }
  for (AdaptMode mode : kModes) {
    Adaptation slow, fast;
    const AdaptationParams p = params(mode);
    slow.advance(0.01, 0, p);
    fast.advance(0.01, 0, p);
    double a = 0, b = 0;
    for (int i = 0; i < 60; ++i) a = slow.advance(100, 1.0 / 30, p).adapted;    // 2 s at 30 fps
    for (int i = 0; i < 240; ++i) b = fast.advance(100, 1.0 / 120, p).adapted;  // 2 s at 120 fps
    EXPECT_NEAR(std::log2(a / b), 0.0, 1e-9) << to_string(mode);
  }
}

TEST(Adaptation, AStrobeMovesTheExposureLessThanTwoPercentAFrameOnceSettled) {
  for (AdaptMode mode : kModes)
    for (int pattern : {2, 3}) {  // every other frame; and 10 Hz at 30 fps (on, on, off)
      Adaptation a;
      const AdaptationParams p = params(mode);
      double prev = 0, worst = 0;
      for (int i = 0; i < 30 * 60; ++i) {
        const bool lit = pattern == 2 ? i % 2 == 0 : i % 3 != 2;
        const double v = a.advance(lit ? 5.0 : 0.05, 1.0 / 30, p).adapted;
        if (i >= 30 * 50) worst = std::max(worst, std::abs(v / prev - 1));  // the last 10 s
        prev = v;
      }
      EXPECT_LT(worst, 0.02) << to_string(mode) << " pattern " << pattern;
    }
}

TEST(Adaptation, NonfiniteInputNeverReachesTheState) {
  for (AdaptMode mode : kModes) {
    Adaptation a;
    const AdaptationParams p = params(mode);
    a.advance(1.0, 0, p);
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY), -1.0, 0.0}) {
      const AdaptationStep s = a.advance(bad, 1.0 / 30, p);
      EXPECT_TRUE(s.rejected);
      EXPECT_TRUE(std::isfinite(s.adapted));
      EXPECT_TRUE(std::isfinite(s.target));
      EXPECT_GT(s.adapted, 0);
    }
    for (double bad_dt : {double(NAN), -1.0, double(INFINITY)}) {
      const double v = a.advance(10.0, bad_dt, p).adapted;
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GT(v, 0);
    }
    EXPECT_NEAR(a.adapted(), 1.0, 1e-12) << "bad time steps count as no time";
  }
  Adaptation fresh;  // a first frame that is bad starts from the fixed key
  EXPECT_EQ(fresh.advance(NAN, 0, params(AdaptMode::exp)).adapted, 0.18);
}

TEST(Adaptation, BlackFramesCannotDriveTheStateToZero) {
  for (AdaptMode mode : kModes) {
    Adaptation a;
    const AdaptationParams p = params(mode);
    a.advance(1000, 0, p);
    double v = 0;
    for (int i = 0; i < 30 * 3600; ++i)
      v = a.advance(1e-4, 1.0 / 30, p).adapted;  // an hour of black
    EXPECT_GE(v, 1e-4 * (1 - 1e-9)) << to_string(mode);
    EXPECT_TRUE(std::isfinite(std::log2(v)));
  }
}

TEST(Adaptation, FirstFrameStartsAdaptedAndFixedModeIgnoresKeys) {
  Adaptation a;
  EXPECT_EQ(a.advance(42.0, 0.5, params(AdaptMode::exp)).adapted, 42.0);
  AdaptationParams none = params(AdaptMode::none);
  none.fixed_key = 0.5;
  Adaptation f;
  for (double k : {1.0, 1e6, 1e-6}) EXPECT_EQ(f.advance(k, 1.0, none).adapted, 0.5);
}

TEST(Adaptation, ExpModeMatchesTheSdkTwoPercentPerFrame) {
  AdaptationParams p = params(AdaptMode::exp);
  p.smoothing = 0;
  Adaptation a;
  a.advance(1.0, 0, p);
  const double v = a.advance(2.0, 1.0 / 30, p).adapted;
  EXPECT_NEAR(v - 1.0, 0.02, 1e-5);  // adapted += (key - adapted) * (1 - 0.98^(30 dt))
}

TEST(Adaptation, CutDetectionJumpsOnAHeldChangeButNotOnAFlash) {
  AdaptationParams p = params(AdaptMode::asym);
  p.cut_detection = true;
  Adaptation a;
  a.advance(1.0, 0, p);
  for (int i = 0; i < 10; ++i) a.advance(1.0, 1.0 / 30, p);
  EXPECT_FALSE(a.advance(1e4, 1.0 / 30, p).cut);  // one frame: could be a flash
  const AdaptationStep back = a.advance(1.0, 1.0 / 30, p);
  EXPECT_FALSE(back.cut);
  EXPECT_LT(back.adapted, 2.0);
  a.advance(1e4, 1.0 / 30, p);
  const AdaptationStep held = a.advance(1e4, 1.0 / 30, p);  // the new level held: a cut
  EXPECT_TRUE(held.cut);
  EXPECT_EQ(held.adapted, 1e4);
}

}  // namespace
}  // namespace hdrcast
