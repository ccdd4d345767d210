// The temporal incoherence measures against hand-computed windows, and the closed forms against
// the step-by-step definitions.
#include "stability/temporal_incoherence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hdrcast {
namespace {

IncoherenceSeries constant(double v) {
  IncoherenceSeries s;
  s.fill(v);
  return s;
}

IncoherenceSeries ramp(double start, double per_frame) {
  IncoherenceSeries s;
  for (int i = 0; i < kIncoherenceWindow; ++i) s[size_t(i)] = start + per_frame * i;
  return s;
}

// One frame brighter by d in the middle of the window.
IncoherenceSeries flash(double base, double d) {
  IncoherenceSeries s = constant(base);
  s[kIncoherenceRadius] += d;
  return s;
}

void expect_both(const IncoherenceSeries& in, const IncoherenceSeries& out, double expected) {
  EXPECT_NEAR(window_incoherence_reference(in, out), expected, 1e-12);
  EXPECT_NEAR(window_incoherence(in, out), expected, 1e-12);
}

// The slope's share of every second moment: 0.25^2 * mean(x^2) = 0.0625 * 110 / 11.
constexpr double kS = 0.625;

TEST(TemporalIncoherence, ConstantSequenceIsCoherent) {
  expect_both(constant(-1.3), constant(0.4), 0.0);
}

TEST(TemporalIncoherence, OutputFollowingAStepIsCoherent) {
  IncoherenceSeries in = constant(0), out = constant(-0.5);
  for (int i = 6; i < kIncoherenceWindow; ++i) {
    in[size_t(i)] = 2.0;    // the input steps up two log units
    out[size_t(i)] = -0.2;  // the output by less, the same way
  }
  expect_both(in, out, 0.0);
}

TEST(TemporalIncoherence, LinearRampsAreCoherentWhateverTheirSlopes) {
  // The least-squares line is taken out of both: a fade is no flicker, in either series.
  expect_both(ramp(0, 0.3), constant(-0.7), 0.0);
  expect_both(constant(1), ramp(-2, -0.1), 0.0);
  expect_both(ramp(3, 1.0), ramp(-2, -0.5), 0.0);
}

TEST(TemporalIncoherence, OutputFlashWhereTheInputHasNone) {
  // Residuals of a centre flash of d: -d/11 ten times and 10d/11 once, so var = 10 d^2 / 121;
  // the input is flat (variance taken as 1e-5, no covariance): C = 1 - sqrt(s / (s + var)).
  for (double d : {0.1, 1.0, 3.0}) {
    const double var = 10 * d * d / 121;
    expect_both(constant(0.5), flash(-0.3, d), 1 - std::sqrt(kS / (kS + var)));
  }
}

TEST(TemporalIncoherence, OutputFlashAgainstTheInputs) {
  // Both flash by d, the output the other way: equal variances, covariance -var, the input's
  // residual scaled by 1: C = 1 - max(0, (s - var) / (s + var)).
  for (double d : {0.2, 1.0}) {
    const double var = 10 * d * d / 121;
    expect_both(flash(0, d), flash(0, -d), 1 - std::max(0.0, (kS - var) / (kS + var)));
  }
  // Large enough, the correlation is negative and C saturates at 1.
  expect_both(flash(0, 5), flash(0, -5), 1.0);
}

TEST(TemporalIncoherence, ClosedFormMatchesTheDefinitionOnRandomWindows) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    IncoherenceSeries in, out;
    const double scale = std::pow(10.0, trial % 7 - 4);  // from tiny wobbles to big swings
    for (int i = 0; i < kIncoherenceWindow; ++i) {
      in[size_t(i)] = scale * n(rng) + 0.1 * i;
      out[size_t(i)] = (trial % 3 ? 0.5 * in[size_t(i)] : 0) + scale * n(rng);
    }
    const double ref = window_incoherence_reference(in, out);
    EXPECT_NEAR(window_incoherence(in, out), ref, 1e-9) << trial;
    EXPECT_GE(ref, 0.0);
    EXPECT_LE(ref, 1.0);
  }
}

TEST(TemporalIncoherence, GlobalMeterSlidesTheWindow) {
  GlobalIncoherence meter;
  std::vector<double> in, out;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  double sum = 0, worst = 0;
  for (int f = 0; f < 40; ++f) {
    in.push_back(u(rng));
    out.push_back(0.3 * in.back() + 0.2 * u(rng));
    const double c = meter.add(in.back(), out.back());
    if (f < kIncoherenceWindow - 1) {
      EXPECT_LT(c, 0) << "no full window before frame 11";
      continue;
    }
    IncoherenceSeries a, b;
    for (int i = 0; i < kIncoherenceWindow; ++i) {
      a[size_t(i)] = in[size_t(f - kIncoherenceWindow + 1 + i)];
      b[size_t(i)] = out[size_t(f - kIncoherenceWindow + 1 + i)];
    }
    EXPECT_NEAR(c, window_incoherence_reference(a, b), 1e-12);
    sum += c;
    worst = std::max(worst, c);
  }
  EXPECT_EQ(meter.windows(), 30u);
  EXPECT_NEAR(meter.mean(), sum / 30, 1e-12);
  EXPECT_DOUBLE_EQ(meter.max(), worst);
}

// Random frames of a few pixels for the local measure: exactly representable in float, so the
// meter (which keeps floats) and the reference see the same numbers.
std::vector<std::vector<LocalSample>> random_frames(int pixels, int frames, unsigned seed,
                                                    double flicker) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> base_in(static_cast<size_t>(pixels)), base_t(static_cast<size_t>(pixels));
  for (int p = 0; p < pixels; ++p) {
    base_in[size_t(p)] = -3 + 5 * u(rng);
    base_t[size_t(p)] = 0.02 + 0.9 * u(rng);
  }
  std::vector<std::vector<LocalSample>> out(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < pixels; ++p) {
      LocalSample s;
      s.in_log10 = double(float(base_in[size_t(p)] + 0.05 * f + 0.1 * u(rng)));
      s.in_signal = p % 9 != 0;
      const double t = base_t[size_t(p)] * (1 + flicker * (u(rng) - 0.5));
      s.out_t = double(float(std::clamp(t, 1e-4, 1.0)));
      out[size_t(f)].push_back(s);
    }
  return out;
}

double meter_on(LocalIncoherence& meter, const std::vector<LocalSample>& frame) {
  std::vector<float> in, t, root;
  std::vector<uint8_t> signal(frame.size());
  for (size_t p = 0; p < frame.size(); ++p) {
    in.push_back(float(frame[p].in_log10));
    t.push_back(float(std::log10(frame[p].out_t)));
    root.push_back(float(std::sqrt(frame[p].out_t)));
    signal[p] = frame[p].in_signal;
  }
  return meter.add(in.data(), signal.data(), t.data(), root.data(), frame.size());
}

TEST(TemporalIncoherence, LocalMeterMatchesTheDefinition) {
  for (double flicker : {0.0, 0.05, 0.5, 1.5}) {
    const auto frames = random_frames(300, 25, 11, flicker);
    LocalIncoherence meter;
    for (size_t f = 0; f < frames.size(); ++f) {
      const double c = meter_on(meter, frames[f]);
      if (f + 1 < size_t(kIncoherenceWindow)) {
        EXPECT_LT(c, 0);
        continue;
      }
      const std::vector<std::vector<LocalSample>> window(
          frames.begin() + long(f) + 1 - kIncoherenceWindow, frames.begin() + long(f) + 1);
      EXPECT_NEAR(c, local_window_reference(window), 1e-9) << flicker << " " << f;
    }
  }
}

TEST(TemporalIncoherence, LocalMeasureGrowsWithFlicker) {
  double last = -1;
  for (double flicker : {0.0, 1.0, 1.9}) {
    const auto frames = random_frames(400, 11, 5, flicker);
    const double c = local_window_reference(frames);
    EXPECT_GT(c, last) << flicker;
    last = c;
  }
}

TEST(TemporalIncoherence, LocalMeasureOfAStillOutputIsZero) {
  // Nothing changes in the output: no variance to weight by, so nothing counts.
  auto frames = random_frames(50, 11, 2, 0.0);
  for (auto& f : frames)
    for (size_t p = 0; p < f.size(); ++p) f[p].out_t = frames[0][p].out_t;
  EXPECT_EQ(local_window_reference(frames), 0.0);
  LocalIncoherence meter;
  double c = -1;
  for (const auto& f : frames) c = meter_on(meter, f);
  EXPECT_EQ(c, 0.0);
}

}  // namespace
}  // namespace hdrcast
