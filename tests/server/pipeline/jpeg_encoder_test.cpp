// The encoder's JPEG is TurboJPEG's, byte for byte: from planes read in place by libjpeg's
// raw-data interface (widths of whole MCUs), and otherwise from TurboJPEG given the luma plane
// at the even size it reads for 4:2:0, never the bytes past the plane.
#include "pipeline/jpeg_encoder.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace hdrcast {
namespace {

// Gradients with noise, so the JPEG has both flat and busy blocks.
Yuv420Image test_planes(int w, int h, uint32_t seed) {
  Yuv420Image f;
  f.resize(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-24, 24);
  const auto put = [&](FrameBytes& plane, int pw, int ph) {
    for (int r = 0; r < ph; ++r)
      for (int c = 0; c < pw; ++c)
        plane[size_t(r) * size_t(pw) + size_t(c)] =
            uint8_t(std::clamp((c * 255) / std::max(pw, 1) / 2 + r % 97 + noise(rng), 0, 255));
  };
  put(f.y, w, h);
  put(f.u, f.chroma_width(), f.chroma_height());
  put(f.v, f.chroma_width(), f.chroma_height());
  return f;
}

// TurboJPEG's bytes for the planes, the luma padded here to the even size it reads.
std::vector<uint8_t> turbojpeg_bytes(const Yuv420Image& f, int quality = 85) {
  const int pw = f.width + f.width % 2, ph = f.height + f.height % 2;
  std::vector<uint8_t> y(size_t(pw) * size_t(ph));
  for (int r = 0; r < ph; ++r)
    for (int c = 0; c < pw; ++c)
      y[size_t(r) * size_t(pw) + size_t(c)] =
          f.y[size_t(std::min(r, f.height - 1)) * size_t(f.width) +
              size_t(std::min(c, f.width - 1))];
  tjhandle tj = tjInitCompress();
  const unsigned char* planes[3] = {y.data(), f.u.data(), f.v.data()};
  const int strides[3] = {pw, f.chroma_width(), f.chroma_width()};
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  std::vector<uint8_t> out;
  if (tjCompressFromYUVPlanes(tj, planes, f.width, strides, f.height, TJSAMP_420, &buf, &size,
                              quality, TJFLAG_FASTDCT) == 0)
    out.assign(buf, buf + size);
  tjFree(buf);
  tjDestroy(tj);
  return out;
}

TEST(JpegEncoder, OddSizesGiveTurboJpegThePaddedLumaItReads) {
  JpegEncoder encoder;
  for (auto [w, h] : {std::pair{97, 31}, std::pair{64, 33}, std::pair{1, 1}, std::pair{30, 7},
                      std::pair{33, 16}, std::pair{64, 48}, std::pair{1920, 1081}}) {
    const Yuv420Image f = test_planes(w, h, uint32_t(w * 7 + h));
    std::vector<uint8_t> got;
    ASSERT_TRUE(encoder.encode(f, 85, got));
    const std::vector<uint8_t> want = turbojpeg_bytes(f, 85);
    ASSERT_FALSE(want.empty());
    EXPECT_EQ(got, want) << w << "x" << h;
    // The same frame again: the reused padding buffer holds nothing of the last one.
    std::vector<uint8_t> again;
    ASSERT_TRUE(encoder.encode(f, 85, again));
    EXPECT_EQ(again, got) << w << "x" << h;
  }
}

TEST(JpegEncoder, PlanesReadInPlaceGiveTurboJpegsBytes) {
  JpegEncoder encoder;
  // Whole MCUs, and heights that end in a part of one (1080 = 67 x 16 + 8), odd ones too.
  for (auto [w, h] : {std::pair{16, 16}, std::pair{16, 1}, std::pair{32, 9}, std::pair{48, 17},
                      std::pair{160, 90}, std::pair{1920, 1080}, std::pair{1920, 1081},
                      std::pair{1280, 720}, std::pair{3840, 2160}, std::pair{64, 3}}) {
    ASSERT_TRUE(PlaneJpegWriter::reads_in_place(w));
    for (int quality : {1, 50, 85, 95, 96, 100}) {
      if (w * h > 1920 * 1081 && quality != 85) continue;  // 4K once is enough
      const Yuv420Image f = test_planes(w, h, uint32_t(w * 31 + h + quality));
      std::vector<uint8_t> got;
      ASSERT_TRUE(encoder.encode(f, quality, got));
      const std::vector<uint8_t> want = turbojpeg_bytes(f, quality);
      ASSERT_FALSE(want.empty());
      EXPECT_EQ(got, want) << w << "x" << h << " at quality " << quality;
    }
  }
}

// A frame longer than the first guess of its length (noise at quality 100): the buffer grows
// and the JPEG is whole; the next frame, a short one, is not left with the long one's tail.
TEST(JpegEncoder, PlaneWriterGrowsItsBufferForALongFrame) {
  const int w = 256, h = 256;
  Yuv420Image noise;
  noise.resize(w, h);
  std::mt19937 rng(7);
  for (FrameBytes* plane : {&noise.y, &noise.u, &noise.v})
    for (uint8_t& b : *plane) b = uint8_t(rng());
  JpegEncoder encoder;
  std::vector<uint8_t> got;
  ASSERT_TRUE(encoder.encode(noise, 100, got));
  EXPECT_GT(got.size(), size_t(w) * size_t(h) / 2 + 65536);  // past the first guess
  EXPECT_EQ(got, turbojpeg_bytes(noise, 100));
  const Yuv420Image flat = test_planes(w, h, 1);
  ASSERT_TRUE(encoder.encode(flat, 85, got));
  EXPECT_EQ(got, turbojpeg_bytes(flat, 85));
}

TEST(JpegEncoder, PlaneWriterRefusesWhatItCannotReadInPlace) {
  PlaneJpegWriter writer;
  std::vector<uint8_t> out;
  Yuv420Image f = test_planes(24, 16, 3);
  EXPECT_FALSE(PlaneJpegWriter::reads_in_place(24));
  EXPECT_FALSE(writer.encode(f, 85, out));
  f = test_planes(32, 16, 3);
  EXPECT_FALSE(writer.encode(f, 0, out));
  EXPECT_FALSE(writer.encode(f, 101, out));
  EXPECT_TRUE(writer.encode(f, 85, out));  // and it still works after a refusal
  EXPECT_EQ(out, turbojpeg_bytes(f, 85));
}

// libjpeg's own error (wider than the 65,500 pixels JPEG allows) comes back as an error with its
// message, and the writer encodes the next frame as if nothing had happened.
TEST(JpegEncoder, PlaneWriterReportsLibjpegsErrorsAndRecovers) {
  PlaneJpegWriter writer;
  std::vector<uint8_t> out;
  const Yuv420Image wide = test_planes(65504, 2, 5);
  const Result<void> r = writer.encode(wide, 85, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("65500"), std::string::npos) << r.error().message;
  const Yuv420Image f = test_planes(48, 20, 6);
  ASSERT_TRUE(writer.encode(f, 85, out));
  EXPECT_EQ(out, turbojpeg_bytes(f, 85));
}

}  // namespace
}  // namespace hdrcast
