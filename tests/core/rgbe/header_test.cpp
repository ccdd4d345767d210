// The header parser: signatures, variables in any order, CRLF, cumulative values, limits, errors.
#include "rgbe/header.h"

#include <gtest/gtest.h>

#include <string>

#include "support/test_support.h"

namespace hdrcast {
namespace {

std::vector<uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

Result<RgbeHeader> parse(const std::string& s, DecodeLimits limits = {}) {
  const auto b = bytes(s);
  return parse_rgbe_header(b, "test.hdr", limits);
}

TEST(RgbeHeader, ReadsAMinimalRadianceHeader) {
  auto h = parse("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 480 +X 640\n");
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(h->program, "RADIANCE");
  EXPECT_EQ(h->width, 640);
  EXPECT_EQ(h->height, 480);
  EXPECT_TRUE(h->orientation.is_standard());
  EXPECT_EQ(h->format, PixelFormat::rgbe);
  EXPECT_EQ(h->data_offset,
            std::string("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 480 +X 640\n").size());
}

TEST(RgbeHeader, AcceptsOtherProgramNamesCrlfAndVariablesAfterFormat) {
  auto h = parse(
      "#?RGBE\r\n# made by a camera\r\nFORMAT= 32-bit_rle_rgbe\r\nEXPOSURE=2\r\n"
      "SOFTWARE=pfstools 2.2\r\nVIEW= -vtv -vp 0 0 0\r\n\r\n-Y 2 +X 3\r\n");
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(h->program, "RGBE");
  EXPECT_EQ(h->exposure, 2.0);
  EXPECT_EQ(h->software, "pfstools 2.2");
  EXPECT_EQ(h->width, 3);
  auto other = parse("#?AUTOPANO\n\n+Y 2 -X 3\n");
  ASSERT_TRUE(other.ok()) << other.error().message;
  EXPECT_EQ(other->program, "AUTOPANO");
  EXPECT_FALSE(other->format_given);
}

TEST(RgbeHeader, ExposureAndColorCorrectionAreCumulative) {
  auto h = parse(
      "#?RADIANCE\nEXPOSURE=2\nFORMAT=32-bit_rle_rgbe\nEXPOSURE= 1.5e+00\n"
      "COLORCORR=1 2 0.5\nCOLORCORR=2 2 2\nPRIMARIES=0.64 0.33 0.30 0.60 0.15 0.06 "
      "0.3127 0.3290\nPIXASPECT=1.5\nGAMMA=2.2\n\n-Y 1 +X 1\n");
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_DOUBLE_EQ(h->exposure, 3.0);
  EXPECT_EQ(h->exposure_lines, 2);
  EXPECT_DOUBLE_EQ(h->color_correction[0], 2.0);
  EXPECT_DOUBLE_EQ(h->color_correction[1], 4.0);
  EXPECT_DOUBLE_EQ(h->color_correction[2], 1.0);
  EXPECT_TRUE(h->primaries_given);
  EXPECT_DOUBLE_EQ(h->primaries[6], 0.3127);
  EXPECT_DOUBLE_EQ(h->pixel_aspect, 1.5);
  ASSERT_TRUE(h->gamma.has_value());
  EXPECT_DOUBLE_EQ(*h->gamma, 2.2);
}

TEST(RgbeHeader, ReadsXyzeFormat) {
  auto h = parse("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->format, PixelFormat::xyze);
}

TEST(RgbeHeader, ParsesAllEightResolutionLines) {
  struct Case {
    const char* line;
    bool y_first, x_negative, y_negative;
    int w, h;
  };
  for (const Case& c :
       {Case{"-Y 2 +X 3", true, false, true, 3, 2}, Case{"-Y 2 -X 3", true, true, true, 3, 2},
        Case{"+Y 2 -X 3", true, true, false, 3, 2}, Case{"+Y 2 +X 3", true, false, false, 3, 2},
        Case{"+X 3 +Y 2", false, false, false, 3, 2}, Case{"-X 3 +Y 2", false, true, false, 3, 2},
        Case{"-X 3 -Y 2", false, true, true, 3, 2}, Case{"+X 3 -Y 2", false, false, true, 3, 2}}) {
    auto h = parse(std::string("#?RADIANCE\n\n") + c.line + "\n");
    ASSERT_TRUE(h.ok()) << c.line << ": " << h.error().message;
    EXPECT_EQ(h->orientation.y_first, c.y_first) << c.line;
    EXPECT_EQ(h->orientation.x_negative, c.x_negative) << c.line;
    EXPECT_EQ(h->orientation.y_negative, c.y_negative) << c.line;
    EXPECT_EQ(h->width, c.w) << c.line;
    EXPECT_EQ(h->height, c.h) << c.line;
    EXPECT_EQ(h->orientation.resolution_line(h->width, h->height), c.line);
  }
}

struct BadHeader {
  const char* name;
  std::string text;
  ErrorCode code;
  const char* message_part;
};

void PrintTo(const BadHeader& b, std::ostream* os) {
  *os << b.name;
}

class RgbeHeaderErrors : public ::testing::TestWithParam<BadHeader> {};

TEST_P(RgbeHeaderErrors, AreRefusedWithAClearMessage) {
  const BadHeader& c = GetParam();
  auto h = parse(c.text, DecodeLimits{});
  ASSERT_FALSE(h.ok()) << c.name;
  EXPECT_EQ(h.error().code, c.code) << h.error().message;
  EXPECT_NE(h.error().message.find("test.hdr"), std::string::npos) << h.error().message;
  EXPECT_NE(h.error().message.find(c.message_part), std::string::npos) << h.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RgbeHeaderErrors,
    ::testing::Values(
        BadHeader{"no_signature", "RADIANCE\n\n-Y 1 +X 1\n", ErrorCode::format, "expected '#?'"},
        BadHeader{"empty", "", ErrorCode::format, "expected '#?'"},
        BadHeader{"truncated_header", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", ErrorCode::truncated,
                  "file ends inside the header"},
        BadHeader{"truncated_resolution", "#?RADIANCE\n\n-Y 1 +X", ErrorCode::truncated,
                  "resolution line"},
        BadHeader{"two_formats",
                  "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n",
                  ErrorCode::format, "second FORMAT"},
        BadHeader{"unknown_format", "#?RADIANCE\nFORMAT=16-bit_lzw\n\n-Y 1 +X 1\n",
                  ErrorCode::unsupported, "16-bit_lzw"},
        BadHeader{"bad_exposure", "#?RADIANCE\nEXPOSURE=bright\n\n-Y 1 +X 1\n", ErrorCode::format,
                  "EXPOSURE expects a positive number"},
        BadHeader{"zero_exposure", "#?RADIANCE\nEXPOSURE=0\n\n-Y 1 +X 1\n", ErrorCode::format,
                  "EXPOSURE"},
        BadHeader{"exposure_overflow", "#?RADIANCE\nEXPOSURE=1e300\nEXPOSURE=1e300\n\n-Y 1 +X 1\n",
                  ErrorCode::format, "out of range"},
        BadHeader{"bad_colorcorr", "#?RADIANCE\nCOLORCORR=1 2\n\n-Y 1 +X 1\n", ErrorCode::format,
                  "three numbers"},
        BadHeader{"bad_primaries", "#?RADIANCE\nPRIMARIES=1 2 3\n\n-Y 1 +X 1\n", ErrorCode::format,
                  "eight numbers"},
        BadHeader{"long_line", "#?RADIANCE\n# " + std::string(3000, 'x') + "\n\n-Y 1 +X 1\n",
                  ErrorCode::format, "longer than 2048"},
        BadHeader{"huge_header",
                  "#?RADIANCE\n" +
                      [] {
                        std::string s;
                        while (s.size() < 70000) s += "# comment line that pads the header out\n";
                        return s;
                      }() +
                      "\n-Y 1 +X 1\n",
                  ErrorCode::format, "header longer than 64 KiB"},
        BadHeader{"bad_axes", "#?RADIANCE\n\n-Z 1 +X 1\n", ErrorCode::format,
                  "expected a line such as"},
        BadHeader{"same_axes", "#?RADIANCE\n\n-Y 1 +Y 1\n", ErrorCode::format, "same"},
        BadHeader{"negative_size", "#?RADIANCE\n\n-Y -5 +X 1\n", ErrorCode::format, "positive"},
        BadHeader{"zero_size", "#?RADIANCE\n\n-Y 0 +X 1\n", ErrorCode::format, "positive"},
        BadHeader{"extra_field", "#?RADIANCE\n\n-Y 1 +X 1 +Z 2\n", ErrorCode::format, "fields"},
        BadHeader{"too_wide", "#?RADIANCE\n\n-Y 1 +X 40000\n", ErrorCode::limit,
                  "exceeds the limit"},
        BadHeader{"too_many_pixels", "#?RADIANCE\n\n-Y 30000 +X 30000\n", ErrorCode::limit,
                  "exceeds"},
        BadHeader{"size_overflow_stb318", "#?RADIANCE\n\n-Y 1073741824 +X 1073741824\n",
                  ErrorCode::limit, "exceeds"},
        BadHeader{"number_overflow", "#?RADIANCE\n\n-Y 99999999999999999999999 +X 1\n",
                  ErrorCode::format, "positive whole numbers"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(RgbeHeader, LimitsAreConfigurable) {
  DecodeLimits tight;
  tight.max_pixels = 100;
  EXPECT_FALSE(parse("#?RADIANCE\n\n-Y 11 +X 10\n", tight).ok());
  EXPECT_TRUE(parse("#?RADIANCE\n\n-Y 10 +X 10\n", tight).ok());
}

}  // namespace
}  // namespace hdrcast

namespace hdrcast {
namespace {

// A sequence's size, once known, is the only one taken: another is ErrorCode::size, before
// anything is allocated, and the message names both sizes.
TEST(RgbeHeader, ARequiredSizeRefusesAnotherWithItsOwnCode) {
  DecodeLimits limits;
  limits.width = 256;
  limits.height = 144;
  EXPECT_TRUE(parse("#?RADIANCE\n\n-Y 144 +X 256\n", limits).ok());
  auto other = parse("#?RADIANCE\n\n-Y 16384 +X 16384\n", limits);
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.error().code, ErrorCode::size);
  EXPECT_NE(other.error().message.find("16384 x 16384, not the 256 x 144"), std::string::npos)
      << other.error().message;
  EXPECT_EQ(to_string(ErrorCode::size), "size");
  EXPECT_EQ(parse("#?RADIANCE\n\n-Y 256 +X 144\n", limits).error().code, ErrorCode::size)
      << "a transposed size is another size";
}

}  // namespace
}  // namespace hdrcast
