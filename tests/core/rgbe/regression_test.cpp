// Known peer-decoder bugs as committed files, and every truncation of small files: errors, no
// crash.
#include <gtest/gtest.h>

#include <filesystem>

#include "base/file_bytes.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

struct Regression {
  const char* file;
  bool decodes;        // true: must decode (to the values checked below)
  ErrorCode code;      // otherwise: the error code
  const char* phrase;  // and a phrase of the message
};

void PrintTo(const Regression& r, std::ostream* os) {
  *os << r.file;
}

class RgbeRegression : public ::testing::TestWithParam<Regression> {};

TEST_P(RgbeRegression, IsAnsweredAsExpected) {
  HDRCAST_KERNELS_OR_SKIP(k);
  const Regression& r = GetParam();
  const std::string path = test::data_dir() + "/regressions/" + r.file;
  RgbeDecoder decoder(*k);
  for (bool to_float : {false, true}) {
    RgbeImage rgbe;
    FloatImage f;
    auto h = to_float ? decoder.decode_file(path, f) : decoder.decode_file(path, rgbe);
    if (r.decodes) {
      ASSERT_TRUE(h.ok()) << h.error().message;
      continue;
    }
    ASSERT_FALSE(h.ok()) << r.file << " decoded";
    EXPECT_EQ(h.error().code, r.code) << h.error().message;
    EXPECT_NE(h.error().message.find(r.file), std::string::npos) << h.error().message;
    EXPECT_NE(h.error().message.find(r.phrase), std::string::npos) << h.error().message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, RgbeRegression,
    ::testing::Values(
        Regression{"stb317_run_past_end.hdr", false, ErrorCode::corrupt,
                   "run of 100 passes the end of channel R, 8 left"},
        Regression{"stb317_literal_past_end.hdr", false, ErrorCode::corrupt,
                   "literal of 50 passes the end of channel G"},
        Regression{"stb318_size_overflow.hdr", false, ErrorCode::limit,
                   "65536 x 65536 exceeds the limit"},
        Regression{"cve_2021_42715_zero_count.hdr", false, ErrorCode::corrupt, "code 0"},
        Regression{"cve_2021_42715_truncated_rle.hdr", false, ErrorCode::truncated, "scanline 3"},
        Regression{"stb1865_flat_after_rle.hdr", true, ErrorCode::corrupt, ""},
        Regression{"directxtex_truncated_header.hdr", false, ErrorCode::truncated,
                   "inside the header"},
        Regression{"directxtex_truncated_resolution.hdr", false, ErrorCode::truncated,
                   "resolution line"},
        Regression{"oiio5342_bomb.hdr", false, ErrorCode::truncated, "decompression bomb"},
        Regression{"imagemagick90_length_mismatch.hdr", false, ErrorCode::corrupt,
                   "declares 32767 pixels"},
        Regression{"old_rle_repeat_past_end.hdr", false, ErrorCode::corrupt,
                   "repeat of 200 passes the end"},
        Regression{"old_rle_repeat_at_start.hdr", false, ErrorCode::corrupt, "no pixel to repeat"},
        Regression{"old_rle_valid_shift.hdr", true, ErrorCode::corrupt, ""}),
    [](const auto& param_info) {
      std::string n = param_info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(RgbeRegressionValues, FlatScanlineAfterRleKeepsBothRows) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeDecoder decoder(*k);
  RgbeImage img;
  ScanlineCounts counts;
  ASSERT_TRUE(
      decoder
          .decode_file(test::data_dir() + "/regressions/stb1865_flat_after_rle.hdr", img, &counts)
          .ok());
  EXPECT_EQ(counts.rle, 1);
  EXPECT_EQ(counts.flat, 1);
  for (int x = 0; x < 8; ++x) {
    EXPECT_EQ(std::vector<uint8_t>(img.row(0) + 4 * x, img.row(0) + 4 * x + 4),
              (std::vector<uint8_t>{200, 100, 50, 129}));
    EXPECT_EQ(std::vector<uint8_t>(img.row(1) + 4 * x, img.row(1) + 4 * x + 4),
              (std::vector<uint8_t>{10, 20, 30, 131}));
  }
}

TEST(RgbeRegressionValues, OldRleRepeatsGrowByABytePerConsecutiveRepeat) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeDecoder decoder(*k);
  RgbeImage img;
  ScanlineCounts counts;
  ASSERT_TRUE(
      decoder.decode_file(test::data_dir() + "/regressions/old_rle_valid_shift.hdr", img, &counts)
          .ok());
  EXPECT_EQ(counts.old_rle, 1);
  for (int x = 0; x < 300; ++x)
    ASSERT_EQ(std::vector<uint8_t>(img.row(0) + 4 * x, img.row(0) + 4 * x + 4),
              (std::vector<uint8_t>{50, 60, 70, 130}))
        << x;
}

// Flat files from writers that never escape (1, 1, 1, n) pixels (see RgbeDecoder): every peer
// reads them as pixels, and so do we, wherever old RLE is impossible.
RgbeImage gradient_with_markers(int width, int height) {
  RgbeImage img;
  img.resize(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t* p = img.row(y) + 4 * x;
      uint8_t v = uint8_t((x + 3 * y) % 200 + 1);  // 1: a marker
      if (x == 0 && v == 2) v = 3;  // (2, 2, 2, E) first would be a new-RLE header: ambiguous
      p[0] = p[1] = p[2] = v;
      p[3] = uint8_t(100 + (x + 3 * y) / 200);
    }
  return img;
}

TEST(RgbeLiteralMarkers, AFlatFileOfExactlyFourBytesAPixelReadsEveryMarkerAsAPixel) {
  HDRCAST_KERNELS_OR_SKIP(k);
  // Rows 0 and 1 put a marker (1, 1, 1, 100) where a repeat would fit in the scanline: only
  // the file's size says they are pixels.
  const RgbeImage img = gradient_with_markers(512, 512);
  RgbeWriteOptions o;
  o.force_flat = true;
  o.escape_flat_markers = false;
  std::vector<uint8_t> file;
  write_rgbe(img, o, file);
  RgbeDecoder decoder(*k);
  RgbeImage back;
  ScanlineCounts counts;
  auto h = decoder.decode(file, "gradient.hdr", back, &counts);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(back.bytes, img.bytes);
  EXPECT_EQ(counts.flat, 512);
  EXPECT_EQ(counts.old_rle, 0);
  EXPECT_GT(counts.literal_markers, 100);  // a marker in most rows
  FloatImage f;
  ASSERT_TRUE(decoder.decode(file, "gradient.hdr", f).ok());
  EXPECT_EQ(f.width, 512);
}

TEST(RgbeLiteralMarkers, AnImpossibleRepeatRereadsItsScanlineAsPixels) {
  HDRCAST_KERNELS_OR_SKIP(k);
  // Three scanlines of 8: valid old RLE (one pixel and a repeat of 7, 8 bytes), then a flat
  // scanline ending in a repeat of 128 with 1 pixel left, then one starting with a marker.
  // The file is not 4 bytes a pixel, so only the impossible markers are read as pixels.
  const std::vector<uint8_t> a = {50, 60, 70, 130}, marker_end = {1, 1, 1, 128},
                             marker_start = {1, 1, 1, 3}, c = {9, 8, 7, 129};
  std::vector<uint8_t> data = a;
  data.insert(data.end(), {1, 1, 1, 7});
  for (int x = 0; x < 7; ++x) data.insert(data.end(), c.begin(), c.end());
  data.insert(data.end(), marker_end.begin(), marker_end.end());
  data.insert(data.end(), marker_start.begin(), marker_start.end());
  for (int x = 0; x < 7; ++x) data.insert(data.end(), c.begin(), c.end());
  const auto file = test::make_file({"FORMAT=32-bit_rle_rgbe"}, "-Y 3 +X 8", data);
  RgbeDecoder decoder(*k);
  RgbeImage img;
  ScanlineCounts counts;
  auto h = decoder.decode(file, "mixed.hdr", img, &counts);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(counts.old_rle, 1);
  EXPECT_EQ(counts.flat, 2);
  EXPECT_EQ(counts.literal_markers, 2);
  EXPECT_EQ(counts.trailing_bytes, 0u);
  auto pixel = [&](int y, int x) {
    return std::vector<uint8_t>(img.row(y) + 4 * x, img.row(y) + 4 * x + 4);
  };
  for (int x = 0; x < 8; ++x) EXPECT_EQ(pixel(0, x), a) << x;
  for (int x = 0; x < 7; ++x) EXPECT_EQ(pixel(1, x), c) << x;
  EXPECT_EQ(pixel(1, 7), marker_end);
  EXPECT_EQ(pixel(2, 0), marker_start);
  for (int x = 1; x < 8; ++x) EXPECT_EQ(pixel(2, x), c) << x;
}

TEST(RgbeLiteralMarkers, AnImpossibleRepeatWithTooFewBytesForPixelsIsStillAnError) {
  HDRCAST_KERNELS_OR_SKIP(k);
  // One pixel and a repeat of 128 for a scanline of 8: 8 bytes, too few for 8 pixels.
  const auto file = test::make_file({}, "-Y 1 +X 8", {50, 60, 70, 130, 1, 1, 1, 128});
  RgbeDecoder decoder(*k);
  RgbeImage img;
  auto h = decoder.decode(file, "short.hdr", img);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().code, ErrorCode::corrupt);
  EXPECT_NE(h.error().message.find("repeat of 128 passes the end of the scanline, 7 left"),
            std::string::npos)
      << h.error().message;
  EXPECT_NE(h.error().message.find("too few to read it as 8 literal pixels"), std::string::npos)
      << h.error().message;
}

// Cut a valid file at every length: each shorter file is an error naming a position, no crash.
void expect_every_truncation_fails(const std::vector<uint8_t>& file, const RgbeKernels& k) {
  RgbeDecoder decoder(k);
  RgbeImage img;
  FloatImage f;
  ASSERT_TRUE(decoder.decode(file, "whole.hdr", img).ok());
  for (size_t n = 0; n < file.size(); ++n) {
    // A copy of exactly n bytes, so a sanitizer sees any read past the end.
    const std::vector<uint8_t> cut(file.begin(), file.begin() + ptrdiff_t(n));
    auto a = decoder.decode(cut, "cut.hdr", img);
    auto b = decoder.decode(cut, "cut.hdr", f);
    ASSERT_FALSE(a.ok()) << "decoded " << n << " of " << file.size() << " bytes";
    ASSERT_FALSE(b.ok());
    EXPECT_NE(a.error().message.find("byte"), std::string::npos) << a.error().message;
  }
}

TEST(RgbeTruncation, EveryTruncationOfASmallRleFileIsAnError) {
  HDRCAST_KERNELS_OR_SKIP(k);
  std::vector<uint8_t> file;
  write_rgbe(test::random_rgbe_image(40, 6, 21), {}, file);
  expect_every_truncation_fails(file, *k);
}

TEST(RgbeTruncation, EveryTruncationOfASmallFlatFileIsAnError) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeWriteOptions o;
  o.force_flat = true;
  std::vector<uint8_t> file;
  write_rgbe(test::random_rgbe_image(12, 5, 22), o, file);
  expect_every_truncation_fails(file, *k);
}

TEST(RgbeTruncation, MissingAndEmptyFilesAreIoOrFormatErrors) {
  RgbeDecoder decoder(rgbe_kernels(KernelIsa::scalar));
  RgbeImage img;
  auto missing = decoder.decode_file(test::temp_path("does-not-exist.hdr"), img);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::io);
  EXPECT_NE(missing.error().message.find("No such file"), std::string::npos);
  const std::string empty = test::temp_path("empty.hdr");
  ASSERT_TRUE(write_file_bytes(empty, {}).ok());
  auto e = decoder.decode_file(empty, img);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ErrorCode::format);
  auto dir = decoder.decode_file(test::data_dir(), img);
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace hdrcast
