// The key's methods against the double reference, on random, real-looking and extreme frames.
#include "key/key_meter.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

#include "generate/procedural_sky.h"
#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

double rel(double a, double b) {
  return std::abs(a - b) / b;
}

FloatImage uniform(int w, int h, float v) {
  FloatImage f;
  f.resize(w, h);
  std::fill(f.rgb.begin(), f.rgb.end(), v);
  return f;
}

TEST(ImageKey, ExactKeyOfAn8KFrameIsWithin1e6OfTheDoubleReference) {
  HDRCAST_KERNELS_OR_SKIP(k);
  // 7680 x 4320 of random HDR content over 40 stops: float sums of 33M logs would drift.
  const FloatImage img = test::random_float_image(7680, 4320, 8, -20, 20);
  const double ref = reference_key(img);
  KeyMeter meter(key_kernels(k->isa));
  const double exact = meter.measure(img, {});
  EXPECT_LT(rel(exact, ref), 1e-6) << "exact " << exact << " reference " << ref;
}

TEST(ImageKey, EachMethodIsWithinItsDocumentedErrorOnRealLookingFrames) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage sky;
  SkyParams p;
  render_sky(p, 1024, 512, sky);
  const double ref = reference_key(sky);
  KeyMeter meter(key_kernels(k->isa));
  KeyOptions o;
  EXPECT_LT(rel(meter.measure(sky, o), ref), 1e-6);
  o.method = KeyMethod::fast;
  EXPECT_LT(rel(meter.measure(sky, o), ref), 1e-4);
  o.method = KeyMethod::exact;
  o.subsample = 4;
  EXPECT_LT(rel(meter.measure(sky, o), ref), 0.02);
  o.subsample = 1;
  o.method = KeyMethod::sdk64;
  EXPECT_LT(rel(meter.measure(sky, o), ref), 0.05);
}

TEST(ImageKey, KeyFromRgbeBytesEqualsTheKeyOfTheDecodedFrame) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage sky;
  render_sky(SkyParams{}, 512, 256, sky);
  RgbeImage rgbe;
  encode_rgbe_image(sky, rgbe);
  for (RgbeConvention c : {RgbeConvention::radiance, RgbeConvention::rgbe}) {
    RgbeHeader h;
    h.exposure = 2.0;
    h.color_correction = {1.0, 0.5, 1.0};
    const RgbeToFloatParams params = rgbe_float_params(h, {c, false});
    FloatImage decoded;
    rgbe_image_to_float(rgbe, params, *k, decoded);
    KeyMeter meter(key_kernels(k->isa));
    const double from_float = reference_key(decoded);
    const double from_bytes = meter.measure(rgbe, params, {});
    EXPECT_LT(rel(from_bytes, from_float), 1e-6) << to_string(c);
  }
}

TEST(ImageKey, ExtremeFramesGiveFiniteSensibleKeys) {
  HDRCAST_KERNELS_OR_SKIP(k);
  KeyMeter meter(key_kernels(k->isa));
  const KeyOptions o;
  EXPECT_NEAR(meter.measure(uniform(64, 32, 0.0f), o), 1e-4, 1e-10);  // black: the key is delta
  EXPECT_NEAR(meter.measure(uniform(64, 32, 1e-30f), o), 1e-4, 1e-10);
  const double huge = meter.measure(uniform(64, 32, FLT_MAX), o);
  EXPECT_TRUE(std::isfinite(huge));
  EXPECT_NEAR(huge / double(FLT_MAX), 1.0, 1e-5);
  FloatImage hot = uniform(64, 32, 0.0f);
  hot.rgb[3 * (16 * 64 + 32)] = FLT_MAX;  // one pixel at the largest value in black
  const double hot_key = meter.measure(hot, o);
  EXPECT_TRUE(std::isfinite(hot_key));
  EXPECT_NEAR(std::log2(hot_key),
              (std::log2(1e-4) * 2047 + std::log2(0.2126 * double(FLT_MAX))) / 2048, 1e-4);
  FloatImage nan = uniform(8, 8, NAN);
  EXPECT_NEAR(meter.measure(nan, o), 1e-4, 1e-10);  // NaN counts as black, never propagates
  EXPECT_TRUE(std::isfinite(meter.measure(uniform(8, 8, INFINITY), o)));
  RgbeImage max_rgbe;
  max_rgbe.resize(16, 16);
  std::fill(max_rgbe.bytes.begin(), max_rgbe.bytes.end(), 255);
  EXPECT_TRUE(std::isfinite(meter.measure(max_rgbe, rgbe_float_params(RgbeHeader{}, {}), o)));
}

TEST(ImageKey, RobustMeteringIgnoresAHotPixelAndALogo) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage f = test::random_float_image(200, 100, 4, -3, 1);
  KeyMeter meter(key_kernels(k->isa));
  KeyOptions robust;
  robust.ignore_bright = 0.02;
  robust.ignore_dark = 0.02;
  const double before = meter.measure(f, robust);
  for (int i = 0; i < 300; ++i)  // a bright logo: 1.5 % of the frame at 1e6
    for (int c = 0; c < 3; ++c) f.rgb[3 * size_t(i * 7) + c] = 1e6f;
  const double plain_after = meter.measure(f, {});
  const double robust_after = meter.measure(f, robust);
  EXPECT_GT(plain_after / reference_key(test::random_float_image(200, 100, 4, -3, 1)), 1.2);
  EXPECT_LT(std::abs(std::log2(robust_after / before)), 0.06);  // a few hundredths of a stop
  KeyOptions none;
  none.ignore_bright = 1e-9;  // a vanishing fraction: the plain mean again, histogram or not
  EXPECT_LT(rel(meter.measure(f, none), plain_after), 1e-5);
}

}  // namespace
}  // namespace hdrcast
