// Against OpenImageIO: its files read by us, and our files read by it, bit for bit (m/256
// convention).
#include <gtest/gtest.h>

#include <cstring>

#include "image_io/float_image_io.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

void expect_bit_equal(const FloatImage& a, const FloatImage& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  for (size_t i = 0; i < a.rgb.size(); ++i)
    ASSERT_EQ(0, std::memcmp(&a.rgb[i], &b.rgb[i], 4))
        << "float " << i << ": " << a.rgb[i] << " vs " << b.rgb[i];
}

TEST(RgbeOpenImageIO, FilesWrittenByOpenImageIOReadTheSame) {
  HDRCAST_KERNELS_OR_SKIP(k);
  for (auto [w, h] : {std::pair{97, 31}, std::pair{5, 7}, std::pair{640, 4}}) {
    const FloatImage src = test::random_float_image(w, h, uint32_t(w), -30, 30);
    const std::string path = test::temp_path("oiio-written.hdr");
    ASSERT_TRUE(write_float_image(path, src).ok());
    FloatImage theirs, ours;
    ASSERT_TRUE(read_float_image(path, theirs).ok());
    RgbeDecoder decoder(*k);
    auto hdr = decoder.decode_file(path, ours, {RgbeConvention::rgbe, false});
    ASSERT_TRUE(hdr.ok()) << hdr.error().message;
    expect_bit_equal(ours, theirs);
  }
}

TEST(RgbeOpenImageIO, FilesWeWriteReadTheSameInOpenImageIO) {
  HDRCAST_KERNELS_OR_SKIP(k);
  for (bool flat : {false, true}) {
    const FloatImage src = test::random_float_image(123, 45, 77, -40, 40);
    RgbeWriteOptions o;
    o.force_flat = flat;
    const std::string path = test::temp_path(flat ? "ours-flat.hdr" : "ours-rle.hdr");
    ASSERT_TRUE(write_rgbe_file(path, src, o).ok());
    FloatImage theirs, ours;
    ASSERT_TRUE(read_float_image(path, theirs).ok());
    RgbeDecoder decoder(*k);
    ASSERT_TRUE(decoder.decode_file(path, ours, {RgbeConvention::rgbe, false}).ok());
    expect_bit_equal(ours, theirs);
  }
}

TEST(FloatImageIO, PfmAndExrRoundTripFloats) {
  const FloatImage src = test::random_float_image(33, 17, 3, -10, 10);
  for (const char* ext : {".pfm", ".exr", ".tif"}) {
    const std::string path = test::temp_path(std::string("float") + ext);
    ASSERT_TRUE(write_float_image(path, src).ok()) << ext;
    FloatImage back;
    ASSERT_TRUE(read_float_image(path, back).ok()) << ext;
    expect_bit_equal(back, src);
  }
  FloatImage none;
  EXPECT_FALSE(read_float_image(test::temp_path("missing.exr"), none).ok());
  EXPECT_FALSE(write_float_image(test::temp_path("x.unknownext"), src).ok());
}

}  // namespace
}  // namespace hdrcast
