// The encoder gives TurboJPEG the luma plane at the even size it reads for 4:2:0: an odd
// frame's last column and row repeated (as libjpeg pads), never the bytes past the plane.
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
std::vector<uint8_t> turbojpeg_bytes(const Yuv420Image& f, int quality) {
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

}  // namespace
}  // namespace hdrcast
