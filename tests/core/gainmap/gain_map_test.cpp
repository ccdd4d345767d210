// The gain map against the tone map it undoes: the SDR picture the kernels make (8-bit codes,
// decoded to linear as a browser does), with the gain map applied at full headroom, gives the
// frame at the tone map's exposure back within a stated error; at no headroom, the SDR picture
// unchanged; the range and capacity follow the frame.
#include "gainmap/gain_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tonemap/kernels_internal.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

double srgb_to_linear(int code) {
  const double v = code / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// The SDR picture of `frame` as the kernels make it: RGBX codes.
std::vector<uint8_t> codes_of(const FloatImage& frame, const ToneKernelParams& p) {
  ToneMapper mapper(tone_kernels(KernelIsa::scalar));
  std::vector<uint8_t> rgbx;
  mapper.to_rgbx(frame, p, rgbx);
  return rgbx;
}

// The same decoded to linear RGB, as a browser has it.
FloatImage sdr_of(const FloatImage& frame, const ToneKernelParams& p) {
  const std::vector<uint8_t> rgbx = codes_of(frame, p);
  FloatImage out;
  out.resize(frame.width, frame.height);
  for (size_t i = 0; i < frame.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c)
      out.rgb[i * 3 + size_t(c)] = float(srgb_to_linear(rgbx[i * 4 + size_t(c)]));
  return out;
}

double luminance(const float* p) {
  return 0.2126 * double(p[0]) + 0.7152 * double(p[1]) + 0.0722 * double(p[2]);
}

ToneKernelParams tone(double exposure, double white) {
  ToneKernelParams p;
  p.exposure = float(exposure);
  p.white = float(white);
  return p;
}

// A smooth frame over `stops` stops of grey and colour, brightest at 2^top after the exposure.
FloatImage ramp(int w, int h, double stops, double top) {
  FloatImage f;
  f.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double l = std::exp2(top - stops + stops * x / (w - 1));
      const double tint = 0.8 + 0.2 * y / (h - 1);
      float* p = f.row(y) + size_t(x) * 3;
      p[0] = float(l * tint);
      p[1] = float(l);
      p[2] = float(l * (1.8 - tint));
    }
  return f;
}

struct Errors {
  double p50 = 0, p99 = 0, max = 0;
};

// |log2 (reconstructed / wanted)| of the luminance, over pixels brighter than 2^-8 of SDR white.
Errors stops_error(const FloatImage& got, const FloatImage& frame, double exposure) {
  std::vector<double> e;
  for (size_t i = 0; i < frame.pixel_count(); ++i) {
    const double want = luminance(&frame.rgb[i * 3]) * exposure;
    if (want < 1.0 / 256) continue;
    e.push_back(std::fabs(std::log2(std::max(luminance(&got.rgb[i * 3]), 1e-9) / want)));
  }
  if (e.empty()) return {};
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[e.size() * 99 / 100], e.back()};
}

TEST(GainMap, TheSdrCurveIsTheKernels) {
  // A grey pixel's SDR luminance is the curve's: its code is the curve's value encoded.
  for (double white : {4.0, 0.0, 1.5})
    for (double ls : {0.001, 0.05, 0.18, 0.7, 1.0, 3.0, 12.0}) {
      FloatImage one;
      one.resize(1, 1);
      std::fill(one.rgb.begin(), one.rgb.end(), float(ls));
      const int code = codes_of(one, tone(1.0, white))[0];
      const double curve = std::min(sdr_luminance(ls, tone(1.0, white)), 1.0);
      EXPECT_EQ(code, srgb8_exact(float(curve))) << "white " << white << ", Ls " << ls;
    }
}

TEST(GainMap, FullHeadroomGivesTheFrameBackWithinAStatedError) {
  const double exposure = 0.5;
  const FloatImage frame = ramp(256, 64, 12, 4);  // 2^-8 to 2^4 of SDR white
  const ToneKernelParams p = tone(exposure, 4.0);
  GainMap map;
  make_gain_map(frame, p, GainMapSettings{}, map);
  EXPECT_EQ(map.width, 64);
  EXPECT_EQ(map.height, 16);
  // The brightest pixel: 2^4 times the exposure, a luminance of 0.986 of its green.
  EXPECT_NEAR(map.peak_log2, 3.0 + std::log2(0.98556), 1e-3);
  EXPECT_NEAR(map.metadata.capacity_max_log2, map.peak_log2, 1e-12);
  EXPECT_GE(map.metadata.min_log2, 0.0) << "Reinhard's curve never brightens";
  const FloatImage sdr = sdr_of(frame, p);
  FloatImage hdr;
  apply_gain_map(sdr, map.values, map.width, map.height, map.metadata,
                 map.metadata.capacity_max_log2, hdr);
  const Errors e = stops_error(hdr, frame, exposure);
  std::printf("12-stop ramp, full headroom: |error| p50 %.4f, p99 %.4f, max %.4f stops\n", e.p50,
              e.p99, e.max);
  // A scale of 4 and 8-bit codes on both sides: a few hundredths of a stop.
  EXPECT_LT(e.p50, 0.02);
  EXPECT_LT(e.p99, 0.06);
  EXPECT_LT(e.max, 0.15);
  const Errors sdr_alone = stops_error(sdr, frame, exposure);
  EXPECT_GT(sdr_alone.max, 2.5) << "the SDR picture alone is far off in the highlights";
}

TEST(GainMap, NoHeadroomLeavesTheSdrPictureAndHalfwayBoostsHalfway) {
  const FloatImage frame = ramp(64, 16, 8, 3);
  const ToneKernelParams p = tone(1.0, 4.0);
  GainMap map;
  make_gain_map(frame, p, GainMapSettings{}, map);
  const FloatImage sdr = sdr_of(frame, p);
  FloatImage none, half, full;
  apply_gain_map(sdr, map.values, map.width, map.height, map.metadata, 0.0, none);
  for (size_t i = 0; i < sdr.rgb.size(); ++i) ASSERT_NEAR(none.rgb[i], sdr.rgb[i], 1e-6);
  apply_gain_map(sdr, map.values, map.width, map.height, map.metadata,
                 map.metadata.capacity_max_log2 / 2, half);
  apply_gain_map(sdr, map.values, map.width, map.height, map.metadata,
                 map.metadata.capacity_max_log2, full);
  const size_t brightest = (sdr.pixel_count() - 1) * 3 + 1;  // green of the last pixel
  auto stops = [brightest](const FloatImage& im) {
    return std::log2(double(im.rgb[brightest]) + 1.0 / 64);
  };
  const double s = stops(sdr), h = stops(half), f = stops(full);
  EXPECT_GT(f, s + 1);
  EXPECT_NEAR(h - s, (f - s) / 2, 0.01) << "half the headroom, half the boost in stops";
}

TEST(GainMap, TheRangeAndTheCapacityFollowTheFrame) {
  const ToneKernelParams p = tone(1.0, 4.0);
  GainMap dim, bright, capped;
  make_gain_map(ramp(32, 8, 4, -1), p, GainMapSettings{}, dim);    // peak half of SDR white
  make_gain_map(ramp(32, 8, 4, 5), p, GainMapSettings{}, bright);  // 32 times SDR white
  GainMapSettings two;
  two.max_stops = 2;
  make_gain_map(ramp(32, 8, 4, 5), p, two, capped);
  EXPECT_NEAR(dim.metadata.capacity_max_log2, 1.0 / 64, 1e-9) << "no headroom above SDR white";
  EXPECT_NEAR(bright.metadata.capacity_max_log2, 5.0 + std::log2(0.98556), 1e-3);
  EXPECT_GT(bright.metadata.max_log2, dim.metadata.max_log2);
  EXPECT_LE(capped.metadata.max_log2, 2.0 + 1.0 / 64);
  EXPECT_DOUBLE_EQ(capped.metadata.capacity_max_log2, 2.0);
  EXPECT_EQ(capped.values.back(), 255) << "boosts past the cap are held at it";
  EXPECT_TRUE(check_gain_map_metadata(dim.metadata).ok());
  EXPECT_TRUE(check_gain_map_metadata(capped.metadata).ok());
  // A black frame still gives metadata that can be written.
  FloatImage black;
  black.resize(8, 8);
  GainMap none;
  make_gain_map(black, p, GainMapSettings{}, none);
  EXPECT_TRUE(check_gain_map_metadata(none.metadata).ok());
  EXPECT_EQ(none.width, 2);
}

}  // namespace
}  // namespace hdrcast
