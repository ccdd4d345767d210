// Blue shift and bloom: what they change, what they leave alone, and the same in every kernel.
#include "tonemap/effects.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <cfloat>
#include <cmath>

#include "key/key_meter.h"
#include "support/test_support.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

FloatImage uniform(int w, int h, float r, float g, float b) {
  FloatImage f;
  f.resize(w, h);
  for (size_t i = 0; i < f.pixel_count(); ++i) {
    f.rgb[3 * i] = r;
    f.rgb[3 * i + 1] = g;
    f.rgb[3 * i + 2] = b;
  }
  return f;
}

TEST(BlueShift, IsTheIdentityInDaylightAndBluesNightKeepingLuminance) {
  EXPECT_EQ(blue_shift_amount(10.0), 0.0);
  EXPECT_NEAR(blue_shift_amount(0.0), 1 - 1.5 / 4.1, 1e-12);
  FloatImage day = uniform(4, 4, 0.3f, 0.5f, 0.2f), copy = day;
  apply_blue_shift(day, 50.0);
  EXPECT_EQ(day.rgb, copy.rgb);
  FloatImage night = uniform(4, 4, 0.01f, 0.01f, 0.01f);
  const double before = reference_key(night, 1e-12);
  apply_blue_shift(night, 0.01);
  // k = 0.634: B / G = (0.366 + 0.634 * 1.27) / (0.366 + 0.634 * 0.97) = 1.19.
  EXPECT_GT(night.rgb[2], night.rgb[1] * 1.15f);
  EXPECT_NEAR(reference_key(night, 1e-12) / before, 1.0, 0.02);
}

TEST(Bloom, SpreadsLightAroundAHotPixelAndNothingWhenNothingIsBright) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage scene = uniform(128, 64, 0.001f, 0.001f, 0.001f);
  scene.row(32)[3 * 64] = scene.row(32)[3 * 64 + 1] = scene.row(32)[3 * 64 + 2] = 1e6f;
  const double adapted = 0.01;
  ToneSettings t;
  const ToneKernelParams p = tone_kernel_params(t, adapted);
  Bloom bloom;
  bloom.compute(scene, t.middle_grey / (adapted + 0.001), BloomSettings{});
  ToneMapper mapper(tone_kernels(k->isa));
  std::vector<uint8_t> plain, bloomed;
  mapper.to_rgbx(scene, p, plain);
  mapper.to_rgbx(scene, p, bloomed, &bloom);
  auto at = [&](const std::vector<uint8_t>& v, int x, int y) {
    return int(v[4 * (size_t(y) * 128 + size_t(x))]);
  };
  EXPECT_GT(at(bloomed, 64 + 8, 32), at(plain, 64 + 8, 32) + 10);  // a glow 8 pixels away
  EXPECT_EQ(at(bloomed, 5, 5), at(plain, 5, 5));                   // none far away
  // A scene with nothing above the threshold: the same bytes with or without bloom.
  const FloatImage calm = test::random_float_image(96, 48, 3, -8, -2);
  Bloom none;
  none.compute(calm, t.middle_grey / (adapted + 0.001), BloomSettings{});
  std::vector<uint8_t> a, b;
  mapper.to_rgbx(calm, p, a);
  mapper.to_rgbx(calm, p, b, &none);
  EXPECT_EQ(a, b);
}

TEST(Bloom, IsBitIdenticalAcrossKernelsAndMatchesTurboJpegThroughYuv) {
  FloatImage scene = test::random_float_image(77, 41, 8, -6, 14);
  scene.rgb[5] = NAN;
  scene.rgb[9] = INFINITY;
  Bloom bloom;
  bloom.compute(scene, 20.0, BloomSettings{});
  for (float v : bloom.quarter().rgb) ASSERT_TRUE(std::isfinite(v));
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.5);
  std::vector<uint8_t> spec;
  ToneMapper(tone_kernels(KernelIsa::scalar)).to_rgbx(scene, p, spec, &bloom);
  tjhandle tj = tjInitCompress();
  for (KernelIsa isa : supported_kernel_isas()) {
    ToneMapper mapper(tone_kernels(isa));
    std::vector<uint8_t> out;
    mapper.to_rgbx(scene, p, out, &bloom);
    EXPECT_EQ(out, spec) << to_string(isa);
    Yuv420Image yuv;
    mapper.to_yuv420(scene, p, yuv, &bloom);
    std::vector<uint8_t> y(
        size_t(tjPlaneWidth(0, 77, TJSAMP_420) * tjPlaneHeight(0, 41, TJSAMP_420)));
    std::vector<uint8_t> u(
        size_t(tjPlaneWidth(1, 77, TJSAMP_420) * tjPlaneHeight(1, 41, TJSAMP_420))),
        v(u.size());
    unsigned char* planes[3] = {y.data(), u.data(), v.data()};
    int strides[3] = {tjPlaneWidth(0, 77, TJSAMP_420), tjPlaneWidth(1, 77, TJSAMP_420),
                      tjPlaneWidth(1, 77, TJSAMP_420)};
    ASSERT_EQ(0, tjEncodeYUVPlanes(tj, out.data(), 77, 4 * 77, 41, TJPF_RGBX, planes, strides,
                                   TJSAMP_420, 0));
    for (int row = 0; row < 41; ++row)
      for (int x = 0; x < 77; ++x)
        ASSERT_EQ(yuv.y[size_t(row * 77 + x)], y[size_t(row * strides[0] + x)])
            << to_string(isa) << " " << x << "," << row;
  }
  tjDestroy(tj);
}

}  // namespace
}  // namespace hdrcast
