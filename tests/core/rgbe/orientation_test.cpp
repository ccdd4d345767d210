// The eight orientations against grids worked out by hand from Radiance's pix2loc.
#include <gtest/gtest.h>

#include "rgbe/decoder.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

// A file of 2 (W) x 3 (H) whose file-order pixels have mantissa 1..6 in R, read back as a
// grid of R values, top row first.
std::vector<std::vector<int>> decode_grid(const std::string& resolution, const RgbeKernels& k) {
  std::vector<uint8_t> data;
  for (int v = 1; v <= 6; ++v) data.insert(data.end(), {uint8_t(v * 10), 0, 0, 128});
  const auto file = test::make_file({}, resolution, data);
  RgbeDecoder decoder(k);
  RgbeImage img;
  auto h = decoder.decode(file, "grid.hdr", img);
  EXPECT_TRUE(h.ok()) << h.error().message;
  std::vector<std::vector<int>> grid(size_t(img.height), std::vector<int>(size_t(img.width)));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) grid[size_t(y)][size_t(x)] = img.row(y)[4 * x] / 10;
  return grid;
}

using Grid = std::vector<std::vector<int>>;

TEST(RgbeOrientation, EachResolutionLinePlacesPixelsAsPix2locSays) {
  HDRCAST_KERNELS_OR_SKIP(k);
  // File order is 1 2 3 4 5 6; scanlines have 2 pixels (Y first) or 3 pixels (X first).
  // Y first: scanline j is a row; -Y rows run top to bottom, -X pixels run right to left.
  EXPECT_EQ(decode_grid("-Y 3 +X 2", *k), (Grid{{1, 2}, {3, 4}, {5, 6}}));
  EXPECT_EQ(decode_grid("-Y 3 -X 2", *k), (Grid{{2, 1}, {4, 3}, {6, 5}}));
  EXPECT_EQ(decode_grid("+Y 3 -X 2", *k), (Grid{{6, 5}, {4, 3}, {2, 1}}));
  EXPECT_EQ(decode_grid("+Y 3 +X 2", *k), (Grid{{5, 6}, {3, 4}, {1, 2}}));
  // X first: scanline j is a column (left to right for +X); +Y pixels run bottom to top.
  EXPECT_EQ(decode_grid("+X 2 +Y 3", *k), (Grid{{3, 6}, {2, 5}, {1, 4}}));
  EXPECT_EQ(decode_grid("-X 2 +Y 3", *k), (Grid{{6, 3}, {5, 2}, {4, 1}}));
  EXPECT_EQ(decode_grid("-X 2 -Y 3", *k), (Grid{{4, 1}, {5, 2}, {6, 3}}));
  EXPECT_EQ(decode_grid("+X 2 -Y 3", *k), (Grid{{1, 4}, {2, 5}, {3, 6}}));
}

TEST(RgbeOrientation, DisplayPositionMatchesTheLiteralPix2loc) {
  // pix2loc as docs/design/reader.md states it, written out separately from the product's version.
  for (const Orientation& o : Orientation::all()) {
    const int w = 5, h = 4;
    const int scanlines = o.y_first ? h : w, length = o.y_first ? w : h;
    for (int j = 0; j < scanlines; ++j)
      for (int i = 0; i < length; ++i) {
        int x, y;
        if (o.y_first) {
          x = i;
          y = j;
        } else {
          x = j;
          y = i;
        }
        if (o.x_negative) x = w - 1 - x;
        if (o.y_negative) y = h - 1 - y;
        const auto p = o.display_position(j, i, w, h);
        ASSERT_EQ(p.col, x) << o.axes();
        ASSERT_EQ(p.row, h - 1 - y) << o.axes();
      }
  }
}

}  // namespace
}  // namespace hdrcast
