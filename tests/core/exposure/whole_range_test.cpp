// The whole RGBE range adapts: constant frames from 1e-4 to the largest RGBE value settle to the
// middle-grey code, frames below the key's delta stay dark, swings between the extremes stay
// finite and approach their key monotonically, on every kernel and both frame forms.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "exposure/exposure_controller.h"
#include "rgbe/encode.h"
#include "support/test_support.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

constexpr double kLargestRgbe = 255.5 * 0x1p119;  // mantissa 255, exponent byte 255: 1.7e38

FloatImage constant_frame(double l) {
  FloatImage f;
  f.resize(16, 8);
  std::fill(f.rgb.begin(), f.rgb.end(), float(std::min(l, kLargestRgbe)));
  return f;
}

// The first pixel's code after the frame's key, adaptation and tone map, from RGBE bytes or
// from float.
struct Player {
  ExposureController controller;
  ToneMapper mapper;
  Scene scene;
  bool from_rgbe;
  Player(KernelIsa isa, bool rgbe, AdaptMode mode = AdaptMode::exp, double delta = 1e-4)
      : controller(key_kernels(isa)), mapper(tone_kernels(isa)), from_rgbe(rgbe) {
    scene.adaptation.mode = mode;
    scene.key.delta = delta;
  }
  FrameExposure last;
  int play(const FloatImage& frame) {
    std::vector<uint8_t> rgbx;
    if (from_rgbe) {
      RgbeImage rgbe;
      encode_rgbe_image(frame, rgbe);
      last = controller.advance(rgbe, RgbeToFloatParams{}, 1.0 / 30, scene);
      mapper.to_rgbx(rgbe, RgbeToFloatParams{},
                     tone_kernel_params(scene.tonemap, last.adapted, SrgbQuality::exact), rgbx);
    } else {
      last = controller.advance(frame, 1.0 / 30, scene);
      mapper.to_rgbx(frame, tone_kernel_params(scene.tonemap, last.adapted, SrgbQuality::exact),
                     rgbx);
    }
    return rgbx[1];  // green: grey frames give one code on every channel
  }
};

// The code of a frame at its own key: Reinhard's curve at middle grey (0.18 with the white
// point at 4), correctly rounded.
int middle_grey_code() {
  std::vector<uint8_t> rgbx;
  reference_tonemap_rgbx(constant_frame(1.0), tone_kernel_params(ToneSettings{}, 1.0), rgbx);
  return rgbx[1];
}

TEST(WholeRange, ExposureBelowFloatsRangeMovesIntoTheInput) {
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, kLargestRgbe);
  EXPECT_EQ(p.input_scale_log2, kInputShiftLog2);
  EXPECT_NEAR(std::ldexp(double(p.exposure), p.input_scale_log2), 0.18 / kLargestRgbe,
              1e-7 * 0.18 / kLargestRgbe);
  EXPECT_EQ(tone_kernel_params(ToneSettings{}, 1e6).input_scale_log2, 0);
}

TEST(WholeRange, ShiftedExposureGivesTheSameCodesOnEveryKernel) {
  // The same frame mapped with exposure e, and with e * 2^64 on the input times 2^-64: powers
  // of two scale every rounding alike, so the codes are equal bit for bit.
  const FloatImage img = test::random_float_image(67, 9, 4, -12, 6);
  RgbeImage rgbe;
  encode_rgbe_image(img, rgbe);
  for (KernelIsa isa : supported_kernel_isas())
    for (bool mirror : {false, true}) {
      SCOPED_TRACE(std::string(to_string(isa)) + (mirror ? " mirror" : ""));
      ToneKernelParams plain;
      plain.exposure = 0.37f;
      plain.mirror = mirror;
      ToneKernelParams shifted = plain;
      shifted.exposure = std::ldexp(0.37f, 64);
      shifted.input_scale_log2 = -64;
      ToneMapper m(tone_kernels(isa));
      std::vector<uint8_t> a, b;
      m.to_rgbx(img, plain, a);
      m.to_rgbx(img, shifted, b);
      EXPECT_EQ(a, b) << "float to RGBX";
      m.to_rgbx(rgbe, RgbeToFloatParams{}, plain, a);
      m.to_rgbx(rgbe, RgbeToFloatParams{}, shifted, b);
      EXPECT_EQ(a, b) << "RGBE to RGBX";
      Yuv420Image ya, yb;
      m.to_yuv420(img, plain, ya);
      m.to_yuv420(img, shifted, yb);
      EXPECT_EQ(ya.y, yb.y) << "float to YUV";
      EXPECT_EQ(ya.u, yb.u);
      m.to_yuv420(rgbe, RgbeToFloatParams{}, plain, ya);
      m.to_yuv420(rgbe, RgbeToFloatParams{}, shifted, yb);
      EXPECT_EQ(ya.y, yb.y) << "RGBE to YUV";
      EXPECT_EQ(ya.v, yb.v);
      std::vector<uint8_t> ref_a, ref_b;
      reference_tonemap_rgbx(img, plain, ref_a);
      reference_tonemap_rgbx(img, shifted, ref_b);
      EXPECT_EQ(ref_a, ref_b) << "the reference";
    }
}

TEST(WholeRange, ConstantFramesSettleToMiddleGreyFrom1eMinus4ToTheLargestRgbeValue) {
  const int grey = middle_grey_code();
  EXPECT_GT(grey, 90);
  std::vector<double> levels = {1e-4, 1e-2, 1.0, 1e10, 1e20, 1e29, 1e30, 1e31, 1e37, kLargestRgbe};
  for (KernelIsa isa : supported_kernel_isas())
    for (bool rgbe : {true, false})
      for (double l : levels) {
        SCOPED_TRACE(fmt::format("{} {} {:g}", to_string(isa), rgbe ? "rgbe" : "float", l));
        Player p(isa, rgbe, AdaptMode::exp, 1e-6);  // delta well below the darkest level
        int code = 0;
        for (int i = 0; i < 30; ++i) code = p.play(constant_frame(l));
        EXPECT_NEAR(code, grey, 2);
        EXPECT_TRUE(std::isfinite(p.last.exposure) && p.last.exposure > 0);
      }
}

TEST(WholeRange, FramesDarkerThanTheDeltaStayDark) {
  for (bool rgbe : {true, false}) {
    Player p(best_kernel_isa(), rgbe);  // delta 1e-4
    int code = 0;
    for (int i = 0; i < 60; ++i) code = p.play(constant_frame(1e-7));
    EXPECT_LE(code, 2) << "1e-7 against a delta of 1e-4: Reinhard keeps it black";
    Player q(best_kernel_isa(), rgbe);
    for (int i = 0; i < 60; ++i) code = q.play(constant_frame(0.0));
    EXPECT_EQ(code, 0);
  }
}

TEST(WholeRange, SwingsBetweenTheExtremesStayFiniteAndSettleWithoutOvershoot) {
  // The low-passed target can still be heading the old way when the key swings back, so the
  // gap to the key may first grow; from its turn on it only shrinks, and the adapted value
  // never passes the key.
  for (AdaptMode mode : {AdaptMode::exp, AdaptMode::asym, AdaptMode::clamp})
    for (bool rgbe : {true, false}) {
      SCOPED_TRACE(fmt::format("{} {}", to_string(mode), rgbe ? "rgbe" : "float"));
      Player p(best_kernel_isa(), rgbe, mode, 1e-6);
      for (int segment = 0; segment < 4; ++segment) {
        const double l = segment % 2 ? kLargestRgbe : 1e-4;
        double last_gap = 0;
        bool turned = false;
        int side = 0;
        for (int i = 0; i < 90; ++i) {
          const int code = p.play(constant_frame(l));
          const FrameExposure& e = p.last;
          ASSERT_TRUE(std::isfinite(e.key) && std::isfinite(e.adapted) &&
                      std::isfinite(e.exposure) && e.exposure > 0);
          ASSERT_GE(code, 0);
          const double signed_gap = std::log2(e.adapted / e.key);
          const double gap = std::abs(signed_gap);
          if (gap > 1e-9) {
            const int s = signed_gap > 0 ? 1 : -1;
            if (side != 0) {
              EXPECT_EQ(s, side) << "passed the key at frame " << i;
            }
            side = s;
          }
          if (i > 0 && gap < last_gap - 1e-9) turned = true;
          if (turned) {
            EXPECT_LE(gap, last_gap + 1e-9) << "frame " << i;
          }
          last_gap = gap;
        }
        if (segment == 0) {
          EXPECT_EQ(last_gap, 0.0) << "a constant first level is adapted to from the start";
        }
      }
    }
}

}  // namespace
}  // namespace hdrcast
