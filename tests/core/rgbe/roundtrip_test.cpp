// Our writer and reader together: every width class, orientation and encoding, bytes and floats.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "rgbe/writer.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

void expect_roundtrip(const RgbeImage& img, const RgbeWriteOptions& options, const RgbeKernels& k,
                      const char* expect_encoding) {
  std::vector<uint8_t> file;
  write_rgbe(img, options, file);
  RgbeDecoder decoder(k);
  RgbeImage back;
  ScanlineCounts counts;
  auto h = decoder.decode(file, "roundtrip.hdr", back, &counts);
  ASSERT_TRUE(h.ok()) << h.error().message;
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  EXPECT_EQ(h->orientation, options.orientation);
  EXPECT_EQ(counts.trailing_bytes, 0u);
  const int scanlines = h->scanline_count();
  if (std::string(expect_encoding) == "rle") {
    EXPECT_EQ(counts.rle, scanlines);
  } else {
    EXPECT_EQ(counts.rle, 0);
  }
  for (size_t i = 0; i < img.pixel_count(); ++i)
    ASSERT_EQ(0, std::memcmp(&back.bytes[4 * i], &img.bytes[4 * i], 4))
        << "pixel " << i << " of " << img.width << "x" << img.height << " "
        << options.orientation.axes();
}

// Random content without pixels a flat scanline would misread (tested on their own below).
RgbeImage without_markers(RgbeImage img) {
  for (size_t i = 0; i < img.pixel_count(); ++i)
    if (img.bytes[4 * i] == 1 || img.bytes[4 * i] == 2) img.bytes[4 * i] = 3;
  return img;
}

TEST(RgbeRoundTrip, EveryWidthFrom1To70) {
  HDRCAST_KERNELS_OR_SKIP(k);
  for (int w = 1; w <= 70; ++w) {
    SCOPED_TRACE(testing::Message() << "width " << w);
    expect_roundtrip(without_markers(test::random_rgbe_image(w, 3, uint32_t(w))), {}, *k,
                     w >= 8 ? "rle" : "flat");
  }
}

TEST(RgbeRoundTrip, RleWidthsExactlyAtTheFormatLimits) {
  HDRCAST_KERNELS_OR_SKIP(k);
  expect_roundtrip(without_markers(test::random_rgbe_image(7, 5, 1)), {}, *k, "flat");
  expect_roundtrip(test::random_rgbe_image(8, 5, 2), {}, *k, "rle");
  expect_roundtrip(test::random_rgbe_image(32767, 2, 3), {}, *k, "rle");
  expect_roundtrip(without_markers(test::random_rgbe_image(32768, 2, 4)), {}, *k, "flat");
}

TEST(RgbeRoundTrip, AllEightOrientationsRleAndFlat) {
  HDRCAST_KERNELS_OR_SKIP(k);
  for (const Orientation& o : Orientation::all())
    for (bool flat : {false, true}) {
      const RgbeImage img = without_markers(test::random_rgbe_image(37, 23, 99));
      RgbeWriteOptions options;
      options.orientation = o;
      options.force_flat = flat;
      SCOPED_TRACE(o.axes() + (flat ? " flat" : " rle"));
      expect_roundtrip(img, options, *k, flat ? "flat" : "rle");
    }
}

TEST(RgbeRoundTrip, LongRunsAndShortLiteralsSurvive) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeImage img;
  img.resize(1000, 4);
  for (int x = 0; x < 1000; ++x)
    for (int y = 0; y < 4; ++y) {
      uint8_t* p = img.row(y) + 4 * x;
      p[0] = uint8_t(x < 600 ? 7 : x % 3);             // a run of 600: split into 127s
      p[1] = uint8_t((x / 2) % 2 ? 9 : 200);           // runs of two: literals
      p[2] = uint8_t(x % 128 == 0 ? 1 : (x / 4) % 5);  // runs of exactly four
      p[3] = 130;
    }
  expect_roundtrip(img, {}, *k, "rle");
}

TEST(RgbeRoundTrip, FlatWriterRenormalisesPixelsThatWouldBeMisread) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeImage img;
  img.resize(10, 2);
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    uint8_t* p = &img.bytes[4 * i];
    p[0] = p[1] = p[2] = 1;  // every pixel an old-RLE repeat marker
    p[3] = uint8_t(130 + i % 3);
  }
  img.bytes[0] = 2;  // first pixel also an RLE header look-alike after renormalising
  RgbeWriteOptions o;
  o.force_flat = true;
  std::vector<uint8_t> file;
  write_rgbe(img, o, file);
  RgbeDecoder decoder(*k);
  FloatImage back, expected;
  FloatDecodeOptions rgbe_convention{RgbeConvention::rgbe, false};
  ASSERT_TRUE(decoder.decode(file, "m.hdr", back, rgbe_convention).ok());
  rgbe_image_to_float(img, rgbe_float_params(RgbeHeader{}, rgbe_convention), *k, expected);
  EXPECT_EQ(back.rgb, expected.rgb);  // the same values (exact in the m/256 convention)
}

TEST(RgbeRoundTrip, FloatEncodeDecodeKeepsRadiancePrecision) {
  HDRCAST_KERNELS_OR_SKIP(k);
  const FloatImage src = test::random_float_image(64, 64, 5, -100, 100);
  std::vector<uint8_t> file;
  write_rgbe(src, RgbeWriteOptions{}, file);
  RgbeDecoder decoder(*k);
  FloatImage back;
  ASSERT_TRUE(decoder.decode(file, "f.hdr", back).ok());
  for (size_t i = 0; i < src.pixel_count(); ++i) {
    const float* s = &src.rgb[3 * i];
    const double max = double(std::max({s[0], s[1], s[2]}));
    for (int c = 0; c < 3; ++c) {
      // One mantissa step of the largest channel, halved by the Radiance +0.5 centring.
      const double err = std::abs(double(back.rgb[3 * i + c]) - double(s[c]));
      ASSERT_LE(err, max / 256.0) << "pixel " << i << " channel " << c << ": " << s[c] << " -> "
                                  << back.rgb[3 * i + c];
    }
  }
}

TEST(RgbeEncode, ExtremesSaturateOrVanishInsteadOfWrapping) {
  uint8_t p[4];
  float_to_rgbe(3.0e38f, 1.0f, 0.0f, p);
  EXPECT_EQ(p[3], 255);
  EXPECT_EQ(p[0], 255);
  float_to_rgbe(std::numeric_limits<float>::infinity(), 0, 0, p);
  EXPECT_EQ(p[3], 255);
  EXPECT_EQ(p[0], 255);
  float_to_rgbe(std::nanf(""), -1.0f, 1e-33f, p);
  EXPECT_EQ(p[0] | p[1] | p[2] | p[3], 0);
  float_to_rgbe(1.0f, 0.5f, 0.25f, p);  // exact powers of two: frexp, not ceil(log2)
  EXPECT_EQ(p[0], 128);
  EXPECT_EQ(p[1], 64);
  EXPECT_EQ(p[2], 32);
  EXPECT_EQ(p[3], 129);
  float_to_rgbe(std::nextafter(1.0f, 0.0f), 0, 0, p);  // just below a power of two: no 256
  EXPECT_EQ(p[0], 255);
  EXPECT_EQ(p[3], 128);
}

TEST(RgbeDecode, ExposureAndColorCorrectionAreDividedOutUnlessRaw) {
  HDRCAST_KERNELS_OR_SKIP(k);
  std::vector<uint8_t> data;
  for (int i = 0; i < 8; ++i)
    data.insert(data.end(), {128, 128, 128, 129});  // 1.0 in rgbe convention
  const auto file =
      test::make_file({"EXPOSURE=2", "COLORCORR=1 2 4", "EXPOSURE=2"}, "-Y 1 +X 8", data);
  RgbeDecoder decoder(*k);
  FloatImage img;
  ASSERT_TRUE(decoder.decode(file, "e.hdr", img, {RgbeConvention::rgbe, false}).ok());
  EXPECT_EQ(img.rgb[0], 0.25f);
  EXPECT_EQ(img.rgb[1], 0.125f);
  EXPECT_EQ(img.rgb[2], 0.0625f);
  ASSERT_TRUE(decoder.decode(file, "e.hdr", img, {RgbeConvention::rgbe, true}).ok());
  EXPECT_EQ(img.rgb[0], 1.0f);
  ASSERT_TRUE(decoder.decode(file, "e.hdr", img, {RgbeConvention::radiance, true}).ok());
  EXPECT_EQ(img.rgb[0], 128.5f / 128.0f);
}

TEST(RgbeDecode, XyzeBecomesRec709WithNeutralsKept) {
  HDRCAST_KERNELS_OR_SKIP(k);
  std::vector<uint8_t> data = {128, 128, 128, 129};  // XYZ = (1, 1, 1)
  const auto file = test::make_file({"FORMAT=32-bit_rle_xyze"}, "-Y 1 +X 1", data);
  RgbeDecoder decoder(*k);
  FloatImage img;
  ASSERT_TRUE(decoder.decode(file, "xyz.hdr", img, {RgbeConvention::rgbe, false}).ok());
  EXPECT_NEAR(img.rgb[0], 1.0f, 1e-6);
  EXPECT_NEAR(img.rgb[1], 1.0f, 1e-6);
  EXPECT_NEAR(img.rgb[2], 1.0f, 1e-6);
  RgbeImage raw;
  auto h = decoder.decode(file, "xyz.hdr", raw);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(raw.format, PixelFormat::xyze);  // the bytes stay XYZE
}

TEST(RgbeDecode, DecoderReusesItsBuffersAcrossFrames) {
  HDRCAST_KERNELS_OR_SKIP(k);
  std::vector<uint8_t> a, b;
  write_rgbe(test::random_rgbe_image(64, 32, 1), {}, a);
  write_rgbe(test::random_rgbe_image(64, 32, 2), {}, b);
  RgbeDecoder decoder(*k);
  FloatImage img;
  ASSERT_TRUE(decoder.decode(a, "a", img).ok());
  const float* storage = img.rgb.data();
  ASSERT_TRUE(decoder.decode(b, "b", img).ok());
  EXPECT_EQ(img.rgb.data(), storage);
}

}  // namespace
}  // namespace hdrcast
