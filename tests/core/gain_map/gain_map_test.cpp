// The gain map against the tone map it undoes: the SDR picture the kernels make (8-bit codes,
// decoded to linear as a browser does), with the gain map applied at full headroom, gives the
// frame at the tone map's exposure back within a stated error; at no headroom, the SDR picture
// unchanged; the range and capacity follow the frame.
#include "gain_map/gain_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "support/test_support.h"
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

// The map's definition, step by step: every pixel's boost in stops by its own logarithm, the
// mean over the block, the range, the 8-bit code.
GainMap reference_map(const FloatImage& frame, const ToneKernelParams& tone,
                      const GainMapSettings& st) {
  GainMap out;
  const int s = st.scale;
  out.width = (frame.width + s - 1) / s;
  out.height = (frame.height + s - 1) / s;
  std::vector<double> stops(size_t(out.width) * size_t(out.height), 0.0);
  std::vector<int> counts(stops.size(), 0);
  const double e = double(tone.exposure) * std::ldexp(1.0, tone.input_scale_log2);
  double peak = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) {
      const float* p = frame.row(y) + size_t(x) * 3;
      double l = double(tone.weights[0]) * double(p[0]) + double(tone.weights[1]) * double(p[1]) +
                 double(tone.weights[2]) * double(p[2]);
      if (!(l > 0)) l = 0;
      const double ls = std::min(l * e, 1e30);
      peak = std::max(peak, ls);
      const double ld = std::min(sdr_luminance(ls, tone), 1.0);
      const size_t b = size_t(y / s) * size_t(out.width) + size_t(x / s);
      stops[b] += std::log2((ls + st.offset) / (ld + st.offset));
      ++counts[b];
    }
  double lo = 1e300, hi = -1e300;
  for (size_t b = 0; b < stops.size(); ++b) {
    stops[b] /= counts[b];
    lo = std::min(lo, stops[b]);
    hi = std::max(hi, stops[b]);
  }
  GainMapMetadata& m = out.metadata;
  m.min_log2 = std::clamp(lo, -st.max_stops, st.max_stops);
  m.max_log2 = std::clamp(hi, m.min_log2 + 1.0 / 64, st.max_stops + 1.0 / 64);
  out.peak_log2 = std::log2(peak);
  m.capacity_max_log2 = std::clamp(out.peak_log2, 1.0 / 64, st.max_stops);
  for (size_t b = 0; b < stops.size(); ++b)
    out.values.push_back(uint8_t(std::lround(
        std::pow(std::clamp((stops[b] - m.min_log2) / (m.max_log2 - m.min_log2), 0.0, 1.0),
                 st.gamma) *
        255)));
  return out;
}

// Noise over 40 stops with black, NaN and huge pixels: every block multiplies ratios from
// 0.98 to 2^100 (at a tiny offset), where a naive product would overflow.
FloatImage stiff_frame(int w, int h) {
  FloatImage f;
  f.resize(w, h);
  uint32_t seed = 7;
  for (float& v : f.rgb) {
    seed = seed * 1664525u + 1013904223u;
    v = float(std::exp2(double(seed >> 8) / double(1 << 24) * 40 - 20));
  }
  f.rgb[0] = 0;
  f.rgb[5] = std::nanf("");
  f.rgb[9] = 3e38f;
  f.rgb[10] = -1;
  return f;
}

TEST(GainMap, OneLogarithmABlockIsThePerPixelDefinition) {
  const FloatImage frame = stiff_frame(103, 37);  // blocks cut by both edges
  for (GainMapSettings st : {GainMapSettings{}, GainMapSettings{16, 16, 2.2, 1e-6},
                             GainMapSettings{1, 3, 0.5, 1}, GainMapSettings{7, 6, 1, 1.0 / 64}}) {
    SCOPED_TRACE(testing::Message() << "scale " << st.scale << ", offset " << st.offset);
    ASSERT_TRUE(check_gain_map_settings(st).ok());
    for (double white : {4.0, 0.0}) {
      const ToneKernelParams p = tone(0.7, white);
      GainMap fast;
      make_gain_map(frame, p, st, fast);
      const GainMap ref = reference_map(frame, p, st);
      ASSERT_EQ(fast.width, ref.width);
      ASSERT_EQ(fast.height, ref.height);
      EXPECT_NEAR(fast.metadata.min_log2, ref.metadata.min_log2, 1e-9);
      EXPECT_NEAR(fast.metadata.max_log2, ref.metadata.max_log2, 1e-9);
      EXPECT_DOUBLE_EQ(fast.metadata.capacity_max_log2, ref.metadata.capacity_max_log2);
      int off = 0;
      for (size_t b = 0; b < ref.values.size(); ++b) {
        ASSERT_LE(std::abs(int(fast.values[b]) - int(ref.values[b])), 1) << "block " << b;
        off += fast.values[b] != ref.values[b];
      }
      EXPECT_LE(off, 2) << "codes differ only where rounding ties at half a code";
    }
  }
}

TEST(GainMap, FromRgbeBytesIsTheMapOfTheDecodedFrame) {
  FloatImage src = ramp(90, 30, 14, 5);
  src.rgb[3] = 0;
  RgbeImage rgbe;
  encode_rgbe_image(src, rgbe);
  RgbeToFloatParams decode;
  decode.scaled = true;
  decode.scale[0] = 0.5f;
  decode.scale[1] = 0.25f;
  decode.scale[2] = 2.0f;
  for (KernelIsa isa : supported_kernel_isas()) {
    SCOPED_TRACE(to_string(isa));
    for (PixelFormat format : {PixelFormat::rgbe, PixelFormat::xyze}) {
      rgbe.format = format;
      FloatImage decoded;
      rgbe_image_to_float(rgbe, decode, rgbe_kernels(isa), decoded);
      const ToneKernelParams p = tone(0.3, 4.0);
      GainMap from_float, from_rgbe;
      make_gain_map(decoded, p, GainMapSettings{}, from_float);
      make_gain_map(rgbe, decode, rgbe_kernels(isa), p, GainMapSettings{}, from_rgbe);
      EXPECT_EQ(from_rgbe.values, from_float.values);
      EXPECT_EQ(from_rgbe.metadata.max_log2, from_float.metadata.max_log2);
      EXPECT_EQ(from_rgbe.peak_log2, from_float.peak_log2);
    }
  }
}

// Bands in reverse order, each on the next of three workers: what a shared team may do.
class ShuffledRows final : public RowRunner {
 public:
  int workers() const override { return 3; }
  void run(int count, int band, const Body& body) override {
    int worker = 0;
    for (int b = (count - 1) / band * band; b >= 0; b -= band, worker = (worker + 1) % 3)
      body(b, std::min(count, b + band), worker);
  }
};

TEST(GainMap, SharedRowsGiveTheSameMap) {
  const FloatImage frame = stiff_frame(301, 157);
  RgbeImage rgbe;
  encode_rgbe_image(frame, rgbe);
  FloatImage decoded;
  rgbe_image_to_float(rgbe, RgbeToFloatParams{}, rgbe_kernels(KernelIsa::scalar), decoded);
  for (int scale : {1, 4, 9}) {
    GainMapSettings st;
    st.scale = scale;
    const ToneKernelParams p = tone(0.7, 4.0);
    GainMap alone, shared, shared_rgbe;
    ShuffledRows rows;
    make_gain_map(decoded, p, st, alone);
    make_gain_map(decoded, p, st, shared, &rows);
    make_gain_map(rgbe, RgbeToFloatParams{}, rgbe_kernels(KernelIsa::scalar), p, st, shared_rgbe,
                  &rows);
    EXPECT_EQ(shared.values, alone.values) << "scale " << scale;
    EXPECT_EQ(shared.metadata.min_log2, alone.metadata.min_log2);
    EXPECT_EQ(shared.metadata.max_log2, alone.metadata.max_log2);
    EXPECT_EQ(shared.peak_log2, alone.peak_log2);
    EXPECT_EQ(shared_rgbe.values, alone.values);
  }
}

TEST(GainMap, SettingsOutsideTheirRangeAreRefusedByName) {
  EXPECT_TRUE(check_gain_map_settings({}).ok());
  auto message = [](GainMapSettings s) { return check_gain_map_settings(s).error().message; };
  EXPECT_NE(message({0, 6, 1, 1.0 / 64}).find("scale"), std::string::npos);
  EXPECT_NE(message({17, 6, 1, 1.0 / 64}).find("scale"), std::string::npos);
  EXPECT_NE(message({4, 17, 1, 1.0 / 64}).find("max_stops"), std::string::npos);
  EXPECT_NE(message({4, std::nan(""), 1, 1.0 / 64}).find("max_stops"), std::string::npos);
  EXPECT_NE(message({4, 6, 0.01, 1.0 / 64}).find("gamma"), std::string::npos);
  EXPECT_NE(message({4, 6, 1, 0}).find("offset"), std::string::npos);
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
