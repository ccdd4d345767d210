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

}  // namespace
}  // namespace hdrcast
