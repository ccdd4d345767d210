// SoakStats on hand-made trace rows: nonfinite values counted per value, the adapted range
// over finite values only, and the worst out_mean step across a nonfinite frame.
#include "soak_stats.h"

#include <gtest/gtest.h>

namespace hdrcast {
namespace {

TraceRow row(double adapted, double out_mean) {
  TraceRow r;
  r.key = r.target = 0.2;
  r.exposure = 0.9;
  r.adapted = adapted;
  r.out_mean = out_mean;
  return r;
}

TEST(SoakStats, AnEmptyRunHasNoFiguresAndFails) {
  const SoakStats s;
  EXPECT_EQ(s.frames(), 0);
  EXPECT_EQ(s.adapted_min(), 0.0);
  EXPECT_EQ(s.adapted_max(), 0.0);
  EXPECT_FALSE(s.passed());
}

TEST(SoakStats, RangeAndWorstStepOfFiniteFrames) {
  SoakStats s;
  s.add(row(0.5, 100));
  s.add(row(0.25, 110));
  s.add(row(2.0, 104));
  EXPECT_EQ(s.frames(), 3);
  EXPECT_EQ(s.nonfinite_values(), 0);
  EXPECT_EQ(s.adapted_min(), 0.25);
  EXPECT_EQ(s.adapted_max(), 2.0);
  EXPECT_EQ(s.worst_out_mean_step(), 10.0);
  EXPECT_TRUE(s.passed());
  const auto j = s.to_json();
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["worst_out_mean_step"], 10.0);
  EXPECT_EQ(j["adapted_min"], 0.25);
}

TEST(SoakStats, NonfiniteValuesAreCountedAndLeftOutOfTheFigures) {
  SoakStats s;
  s.add(row(0.5, 100));
  TraceRow bad = row(NAN, INFINITY);
  bad.exposure = -INFINITY;
  s.add(bad);            // three nonfinite values in one frame
  s.add(row(0.75, 90));  // no step from a nonfinite mean
  EXPECT_EQ(s.nonfinite_values(), 3);
  EXPECT_FALSE(s.passed());
  EXPECT_EQ(s.adapted_min(), 0.5);
  EXPECT_EQ(s.adapted_max(), 0.75);
  EXPECT_EQ(s.worst_out_mean_step(), 0.0);
}

TEST(SoakStats, StabilityOnlyWhenMeasuredAndOverFullWindows) {
  SoakStats plain;
  plain.add(row(0.5, 100));
  EXPECT_FALSE(plain.measured());
  EXPECT_FALSE(plain.to_json().contains("stability"));
  EXPECT_TRUE(plain.summary_line().empty());
  SoakStats s;
  for (int i = 0; i < 20; ++i) {
    TraceRow r = row(0.5, 100);
    r.key = i % 2 ? 0.4 : 0.2;                              // one stop up and down
    r.out_log2_mean = i % 2 ? -2.5 : -3.0;                  // half a stop the same way
    r.incoherence = i < 10 ? double(NAN) : 0.01 * (i - 9);  // no window before frame 11
    r.local_incoherence = i < 10 ? double(NAN) : 0.02;
    s.add(r);
  }
  ASSERT_TRUE(s.measured());
  EXPECT_EQ(s.global_incoherence().windows, 10);
  EXPECT_NEAR(s.global_incoherence().mean, 0.055, 1e-12);
  EXPECT_NEAR(s.global_incoherence().max, 0.10, 1e-12);
  EXPECT_NEAR(s.local_incoherence().mean, 0.02, 1e-12);
  const auto b = s.brightness_change();
  EXPECT_EQ(b.steps, 19);
  EXPECT_NEAR(b.max, 0.5, 1e-12);
  EXPECT_NEAR(b.gain, 0.5, 1e-12);
  EXPECT_NEAR(b.explained, 1.0, 1e-12);
  const auto j = s.to_json();
  EXPECT_EQ(j["stability"]["temporal_incoherence"]["windows"], 10);
  EXPECT_NE(s.summary_line().find("temporal incoherence global 0.0550"), std::string::npos)
      << s.summary_line();
}

}  // namespace
}  // namespace hdrcast
