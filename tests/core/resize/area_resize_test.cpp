// The area resizer against hand-computed means: constant planes, whole-ratio blocks, a
// fractional ratio, interleaved channels kept apart, and the YUV planes' sizes.
#include "resize/area_resize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace hdrcast {
namespace {

TEST(AreaResize, AxisSharesSumToOneAndCoverTheSource) {
  for (auto [n, m] : {std::pair{1920, 640}, {1920, 641}, {7, 3}, {5, 5}, {100, 1}}) {
    AreaAxis a(n, m);
    ASSERT_EQ(int(a.first.size()), m);
    double covered = 0;
    for (int i = 0; i < m; ++i) {
      double sum = 0;
      for (int k = 0; k < a.count[size_t(i)]; ++k)
        sum += double(a.weights[size_t(a.offset[size_t(i)] + k)]);
      EXPECT_NEAR(sum, 1.0, 1e-6) << n << " -> " << m << " at " << i;
      EXPECT_GE(a.first[size_t(i)], 0);
      EXPECT_LE(a.first[size_t(i)] + a.count[size_t(i)], n);
      covered += a.count[size_t(i)];
    }
    EXPECT_GE(covered, n) << "every source pixel counts somewhere";
  }
}

TEST(AreaResize, ConstantStaysConstantAndWholeRatiosAverageBlocks) {
  AreaResizer r;
  std::vector<uint8_t> src(12 * 6, 77), dst(5 * 4);
  r.resize(src.data(), 12, 6, 12, 1, dst.data(), 5, 4, 5);
  for (uint8_t v : dst) EXPECT_EQ(v, 77);
  // 4 x 4 to 2 x 2: each output the rounded mean of its 2 x 2 block.
  const std::vector<uint8_t> block = {0,   10,  100, 101, 20,  31,  102, 104,
                                      255, 255, 1,   2,   254, 255, 3,   3};
  std::vector<uint8_t> out(4);
  r.resize(block.data(), 4, 4, 4, 1, out.data(), 2, 2, 2);
  EXPECT_EQ(out[0], 15);   // (0 + 10 + 20 + 31) / 4 = 15.25
  EXPECT_EQ(out[1], 102);  // 101.75
  EXPECT_EQ(out[2], 255);  // 254.75
  EXPECT_EQ(out[3], 2);    // 2.25
}

TEST(AreaResize, AFractionalRatioWeighsPartlyCoveredPixels) {
  // 3 pixels to 2: output 0 covers pixel 0 and half of pixel 1, output 1 the rest.
  AreaResizer r;
  const std::vector<uint8_t> src = {0, 90, 180};
  std::vector<uint8_t> dst(2);
  r.resize(src.data(), 3, 1, 3, 1, dst.data(), 2, 1, 2);
  EXPECT_EQ(dst[0], 30);   // (0 + 0.5 * 90) / 1.5
  EXPECT_EQ(dst[1], 150);  // (0.5 * 90 + 180) / 1.5
  // A gradient keeps its mean within half a level.
  std::vector<uint8_t> ramp(1920 * 4), small(641 * 2);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 1920; ++x) ramp[size_t(y * 1920 + x)] = uint8_t(x * 255 / 1919);
  r.resize(ramp.data(), 1920, 4, 1920, 1, small.data(), 641, 2, 641);
  const double mean_in = std::accumulate(ramp.begin(), ramp.end(), 0.0) / double(ramp.size());
  const double mean_out = std::accumulate(small.begin(), small.end(), 0.0) / double(small.size());
  EXPECT_NEAR(mean_out, mean_in, 0.5);
}

TEST(AreaResize, InterleavedChannelsStayApartAndStridesAreHonoured) {
  AreaResizer r;
  // 4 x 2 RGBX, rows 20 bytes apart (4 bytes of padding): R = 10, G = 200, B = x * 50, X = 255.
  std::vector<uint8_t> src(20 * 2, 9);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      uint8_t* p = &src[size_t(y * 20 + x * 4)];
      p[0] = 10;
      p[1] = 200;
      p[2] = uint8_t(x * 50);
      p[3] = 255;
    }
  std::vector<uint8_t> dst(2 * 4 + 3, 0);
  r.resize(src.data(), 4, 2, 20, 4, dst.data(), 2, 1, 11);
  EXPECT_EQ(dst[0], 10);
  EXPECT_EQ(dst[1], 200);
  EXPECT_EQ(dst[2], 25);  // (0 + 50) / 2
  EXPECT_EQ(dst[3], 255);
  EXPECT_EQ(dst[6], 125);  // (100 + 150) / 2
}

TEST(AreaResize, YuvPlanesTakeTheirOwnSizes) {
  Yuv420Image in, out;
  in.resize(97, 49);
  std::fill(in.y.begin(), in.y.end(), 200);
  std::fill(in.u.begin(), in.u.end(), 90);
  std::fill(in.v.begin(), in.v.end(), 160);
  out.resize(33, 17);
  AreaResizer r;
  r.resize(in, out);
  EXPECT_EQ(out.y.size(), 33u * 17u);
  EXPECT_EQ(out.u.size(), 17u * 9u);
  for (uint8_t v : out.y) EXPECT_EQ(v, 200);
  for (uint8_t v : out.u) EXPECT_EQ(v, 90);
  for (uint8_t v : out.v) EXPECT_EQ(v, 160);
}

}  // namespace
}  // namespace hdrcast

namespace hdrcast {
namespace {

TEST(AreaResize, EnlargingTakesThePixelsUnderEachOutputByTheirShare) {
  // 2 -> 3: the middle output pixel lies half on each source pixel; a constant stays constant.
  const std::vector<uint8_t> src = {0, 200};
  std::vector<uint8_t> out(3);
  AreaResizer r;
  r.resize(src.data(), 2, 1, 2, 1, out.data(), 3, 1, 3);
  EXPECT_EQ(out, (std::vector<uint8_t>{0, 100, 200}));
  const std::vector<uint8_t> flat(4 * 3, 77);
  std::vector<uint8_t> big(11 * 7);
  r.resize(flat.data(), 4, 3, 4, 1, big.data(), 11, 7, 11);
  for (uint8_t v : big) EXPECT_EQ(v, 77);
}

TEST(AreaResize, ALetterBoxFitsThePictureCentredAtEvenOffsets) {
  // Narrower than the box: as tall, bars left and right.
  LetterBox b = letter_box(64, 36, 96, 48);
  EXPECT_EQ(b.height, 48);
  EXPECT_EQ(b.width, 85);  // 64 x 48 / 36 = 85.3
  EXPECT_EQ(b.x, 4);       // (96 - 85) / 2 = 5, even: 4
  EXPECT_EQ(b.y, 0);
  // Wider: as wide, bars above and below; larger or smaller than the box alike.
  b = letter_box(1920, 800, 1280, 720);
  EXPECT_EQ(b.width, 1280);
  EXPECT_EQ(b.height, 533);
  EXPECT_EQ(b.y, 92);  // (720 - 533) / 2 = 93, even: 92
  b = letter_box(40, 20, 1920, 1080);
  EXPECT_EQ(b.width, 1920);
  EXPECT_EQ(b.height, 960);
  EXPECT_EQ(b.y, 60);
  // The same aspect fills the box; the picture always stays inside it.
  b = letter_box(48, 24, 96, 48);
  EXPECT_EQ(b.x, 0);
  EXPECT_EQ(b.width, 96);
  for (int w : {1, 3, 17, 1000, 8191})
    for (int h : {1, 5, 64, 4095}) {
      const LetterBox f = letter_box(w, h, 333, 201);
      EXPECT_GE(f.width, 1);
      EXPECT_GE(f.height, 1);
      EXPECT_LE(f.x + f.width, 333) << w << "x" << h;
      EXPECT_LE(f.y + f.height, 201) << w << "x" << h;
      EXPECT_EQ(f.x % 2, 0);
      EXPECT_EQ(f.y % 2, 0);
    }
}

}  // namespace
}  // namespace hdrcast
