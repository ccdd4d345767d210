// Cube maps: face addressing, texels taken from the right source pixel (borders included),
// faces that meet without seams, and XYZE sources.
#include "envmap/cube_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rgbe/decoder.h"
#include "support/envmap_support.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

uint32_t word_at(const RgbeImage& img, int x, int y) {
  uint32_t w;
  std::memcpy(&w, img.row(y) + 4 * size_t(x), 4);
  return w;
}

// The source pixel of a direction, worked out here from the angles rather than by the library.
void source_pixel(const double d[3], int w, int h, int& x, int& y) {
  const double len = std::hypot(d[0], d[1], d[2]);
  const double lat = std::asin(std::clamp(d[1] / len, -1.0, 1.0));  // latitude, + up
  const double lon = std::atan2(d[2], d[0]);                        // in (-pi, pi]
  const double pi = std::numbers::pi;
  y = std::clamp(int(std::floor((pi / 2 - lat) / pi * h)), 0, h - 1);
  x = std::clamp(int(std::floor((lon < 0 ? lon + 2 * pi : lon) / (2 * pi) * w)), 0, w - 1);
}

TEST(CubeMap, FaceCoordinatesInvertFaceDirections) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> c(-1, 1);
  for (int f = 0; f < kCubeFaces; ++f)
    for (int i = 0; i < 1000; ++i) {
      const double sc = c(rng), tc = c(rng);
      double d[3], u, v;
      int face;
      cube_face_direction(f, sc, tc, d);
      cube_face_coords(d, face, u, v);
      ASSERT_EQ(face, f);
      ASSERT_NEAR(u, (sc + 1) / 2, 1e-12);
      ASSERT_NEAR(v, (tc + 1) / 2, 1e-12);
    }
  // Each face looks along its own axis, and +Y is up.
  const double axes[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int f = 0; f < kCubeFaces; ++f) {
    double d[3];
    cube_face_direction(f, 0, 0, d);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(d[k], axes[f][k]) << "face " << f;
  }
}

TEST(CubeMap, EquirectangularMappingMatchesTheGeneratorsConvention) {
  for (int y = 0; y < 64; y += 7)
    for (int x = 0; x < 128; x += 5) {
      double d[3];
      equirect_direction(x, y, 128, 64, d);
      int sx, sy, lx, ly;
      source_pixel(d, 128, 64, sx, sy);
      equirect_pixel(d, 128, 64, lx, ly);
      EXPECT_EQ(sx, x);
      EXPECT_EQ(sy, y);
      EXPECT_EQ(lx, x);
      EXPECT_EQ(ly, y);
    }
}

TEST(CubeMap, EveryTexelIsTheSourcePixelAtItsCentreBordersIncluded) {
  HDRCAST_KERNELS_OR_SKIP(kernels);
  const RgbeImage env = test::random_rgbe_image(300, 150, 11);
  CubeMapBuilder builder(*kernels);
  CubeMap cube;
  const int face = 24;
  builder.build(env, face, RgbeToFloatParams{}, true, cube);
  ASSERT_EQ(cube.stride, face + 2);
  ASSERT_EQ(cube.rgbe.size(), size_t(6 * 26 * 26));
  ASSERT_EQ(cube.linear.size(), 3 * cube.rgbe.size());
  for (int f = 0; f < kCubeFaces; ++f)
    for (int ty = -1; ty <= face; ++ty)
      for (int tx = -1; tx <= face; ++tx) {
        double d[3];
        cube_face_direction(f, (tx + 0.5) / face * 2 - 1, (ty + 0.5) / face * 2 - 1, d);
        int x, y;
        source_pixel(d, env.width, env.height, x, y);
        const size_t k = cube.index(f, tx, ty);
        ASSERT_EQ(cube.rgbe[k], word_at(env, x, y)) << "face " << f << " texel " << tx << "," << ty;
        float rgb[3];
        kernels->rgbe_to_float(reinterpret_cast<const uint8_t*>(&cube.rgbe[k]), rgb, 1,
                               RgbeToFloatParams{});
        for (int c = 0; c < 3; ++c) ASSERT_EQ(cube.linear[3 * k + size_t(c)], rgb[c]);
      }
}

// Across every edge of every face, the border texel (one step past the edge) points where the
// neighbouring face's first texel points, to within a texel: bilinear taps at the edge read
// the same part of the sky from either side.
TEST(CubeMap, BordersAgreeWithTheNeighbouringFace) {
  HDRCAST_KERNELS_OR_SKIP(kernels);
  // Smooth source: neighbours in direction have neighbouring values.
  const RgbeImage env = test::environment_of(512, 256, test::direction_colour);
  CubeMapBuilder builder(*kernels);
  CubeMap cube;
  const int face = 32;
  builder.build(env, face, RgbeToFloatParams{}, true, cube);
  double worst = 0;
  for (int f = 0; f < kCubeFaces; ++f)
    for (int i = 0; i < face; ++i) {
      const int border[4][2] = {{-1, i}, {face, i}, {i, -1}, {i, face}};
      for (const auto& b : border) {
        double d[3], u, v;
        int nf;
        cube_face_direction(f, (b[0] + 0.5) / face * 2 - 1, (b[1] + 0.5) / face * 2 - 1, d);
        cube_face_coords(d, nf, u, v);
        ASSERT_NE(nf, f);
        const int nx = std::clamp(int(u * face), 0, face - 1),
                  ny = std::clamp(int(v * face), 0, face - 1);
        const size_t a = cube.index(f, b[0], b[1]), n = cube.index(nf, nx, ny);
        for (int c = 0; c < 3; ++c) {
          const double x = cube.linear[3 * a + size_t(c)], y = cube.linear[3 * n + size_t(c)];
          worst = std::max(worst, std::fabs(std::log2(x / y)));
        }
      }
    }
  // Neighbouring texels of this source differ by at most 2 * 2 * (1.5 / 32 rad) ~ 0.2 stops
  // (plus RGBE rounding); a seam (a wrong face or a flipped axis) is stops apart.
  EXPECT_LT(worst, 0.25);
}

TEST(CubeMap, XyzeSourcesBecomeRgbTexels) {
  HDRCAST_KERNELS_OR_SKIP(kernels);
  RgbeImage env = test::random_rgbe_image(64, 32, 3);
  env.format = PixelFormat::xyze;
  CubeMapBuilder builder(*kernels);
  CubeMap cube;
  builder.build(env, 8, RgbeToFloatParams{}, true, cube);
  // Texel (0,0) of +X holds the converted, re-encoded source pixel.
  double d[3];
  cube_face_direction(0, 1.0 / 8 - 1, 1.0 / 8 - 1, d);
  int x, y;
  source_pixel(d, 64, 32, x, y);
  FloatImage rgb;
  rgbe_image_to_float(env, RgbeToFloatParams{}, *kernels, rgb);
  const float* want = rgb.row(y) + 3 * size_t(x);
  const float* got = &cube.linear[3 * cube.index(0, 0, 0)];
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], want[c],
                0.01 * double(std::max(want[0], std::max(want[1], want[2]))) + 1e-30);
}

TEST(CubeMap, ReusedBuilderFollowsSizeChanges) {
  HDRCAST_KERNELS_OR_SKIP(kernels);
  CubeMapBuilder builder(*kernels);
  CubeMap cube;
  const RgbeImage a = test::random_rgbe_image(64, 32, 1), b = test::random_rgbe_image(100, 50, 2);
  builder.build(a, 8, RgbeToFloatParams{}, false, cube);
  EXPECT_TRUE(cube.linear.empty());
  builder.build(b, 16, RgbeToFloatParams{}, false, cube);
  ASSERT_EQ(cube.face, 16);
  double d[3];
  cube_face_direction(3, (5 + 0.5) / 16 * 2 - 1, (9 + 0.5) / 16 * 2 - 1, d);
  int x, y;
  source_pixel(d, 100, 50, x, y);
  EXPECT_EQ(cube.rgbe[cube.index(3, 5, 9)], word_at(b, x, y));
}

}  // namespace
}  // namespace hdrcast
