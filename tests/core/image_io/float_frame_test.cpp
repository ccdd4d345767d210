// Frames in float formats through the OpenImageIO module: OpenEXR as renderers write it (half and
// float, every compression, scanline and tiled, Blender's layer names, a data window, other
// primaries, luminance only and luminance/chroma), and the errors a bad file gets.
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "image_io/chromaticities.h"
#include "image_io/float_image_io.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

struct ExrFile {
  int width = 48, height = 20;
  std::vector<std::string> channels = {"R", "G", "B"};
  OIIO::TypeDesc type = OIIO::TypeDesc::HALF;
  std::string compression = "zip";
  int tile = 0;                // > 0: tiled
  int x = 0, y = 0;            // the data window's origin
  int full_w = 0, full_h = 0;  // the display window (0: the data window)
  const float* chromaticities = nullptr;
};

// Channel c of pixel i: a smooth, positive pattern, different per channel.
float value_of(int c, size_t i) {
  return 0.05f + 0.37f * float(c + 1) + 0.013f * float(i % 97) + float(i % 5) * 0.25f;
}

void write_exr(const std::string& path, const ExrFile& f) {
  OIIO::ImageSpec spec(f.width, f.height, int(f.channels.size()), f.type);
  spec.channelnames = f.channels;
  spec.x = f.x;
  spec.y = f.y;
  spec.full_x = 0;
  spec.full_y = 0;
  spec.full_width = f.full_w > 0 ? f.full_w : f.width;
  spec.full_height = f.full_h > 0 ? f.full_h : f.height;
  spec.attribute("compression", f.compression);
  if (f.tile > 0) {
    spec.tile_width = f.tile;
    spec.tile_height = f.tile;
  }
  if (f.chromaticities)
    spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), f.chromaticities);
  std::vector<float> data(size_t(f.width) * size_t(f.height) * f.channels.size());
  for (size_t i = 0; i < size_t(f.width) * size_t(f.height); ++i)
    for (size_t c = 0; c < f.channels.size(); ++c)
      data[i * f.channels.size() + c] = value_of(int(c), i);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, data.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

// v rounded to half, as a half channel stores it.
float as_half(float v) {
  uint16_t h = 0;
  float back = 0;
  OIIO::convert_pixel_values(OIIO::TypeDesc::FLOAT, &v, OIIO::TypeDesc::HALF, &h, 1);
  OIIO::convert_pixel_values(OIIO::TypeDesc::HALF, &h, OIIO::TypeDesc::FLOAT, &back, 1);
  return back;
}

TEST(FloatFrames, EveryCompressionScanlineAndTiledGivesTheValuesWritten) {
  const std::vector<std::pair<std::string, double>> compressions = {
      {"none", 0},  {"rle", 0},   {"zips", 0},   {"zip", 0},    {"piz", 0},
      {"pxr24", 0}, {"b44", 0.1}, {"b44a", 0.1}, {"dwaa", 0.1}, {"dwab", 0.1}};
  for (const auto& [compression, tolerance] : compressions)
    for (int tile : {0, 16}) {
      ExrFile f;
      f.compression = compression;
      f.tile = tile;
      const std::string path = test::temp_path("frame-" + compression + ".exr");
      write_exr(path, f);
      FloatImage img;
      FloatFrameInfo info;
      ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok()) << compression;
      ASSERT_EQ(img.width, f.width);
      ASSERT_EQ(img.height, f.height);
      EXPECT_EQ(info.channels, "R, G, B");
      EXPECT_EQ(info.pixel_type, "half");
      double worst = 0;
      for (size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) {
          const double want = double(as_half(value_of(c, i)));
          worst = std::max(worst, std::fabs(double(img.rgb[3 * i + c]) - want) / want);
        }
      EXPECT_LE(worst, tolerance) << compression << (tile ? " tiled" : " scanline");
    }
}

// A picture as a renderer's: smooth light, a flat sky, and noise in the lower half that ZIP
// cannot shrink (OpenEXR then stores those chunks as they are).
std::vector<float> rendered_picture(int w, int h) {
  std::vector<float> px(size_t(w) * size_t(h) * 3);
  uint32_t seed = 12345;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        seed = seed * 1664525u + 1013904223u;
        const float noise = float(seed >> 8) / float(1 << 24);
        const float light = 0.02f + 3.0f * float(x) / float(w) * float(c + 1);
        px[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c)] =
            y < h / 4   ? 0.8f
            : y < h / 2 ? light
                        : light * (0.5f + 40.0f * noise);
      }
  return px;
}

// 21 chunks of 32 lines (ZIP: of 16) over a few tasks: PIZ chunks two at a time, and one alone.
// Half, float, and half R and B with a float G (read as float: PIZ then undoes a chunk into
// OpenEXR's unpacked layout, and OpenEXR converts).
TEST(FloatFrames, TheChunkReaderGivesOpenImageIOsValuesBitForBit) {
  const int w = 200, h = 666;
  const std::vector<float> picture = rendered_picture(w, h);
  const OIIO::TypeDesc half = OIIO::TypeDesc::HALF, flt = OIIO::TypeDesc::FLOAT;
  for (const std::vector<OIIO::TypeDesc>& types :
       {std::vector<OIIO::TypeDesc>{half, half, half}, {flt, flt, flt}, {half, flt, half}})
    for (const char* compression : {"none", "rle", "zips", "zip", "piz"}) {
      const std::string path = test::temp_path(std::string("frame-chunks-") + compression + ".exr");
      const OIIO::TypeDesc type = types[0] == types[1] ? types[0] : OIIO::TypeDesc::UNKNOWN;
      OIIO::ImageSpec spec(w, h, 3, types[0]);
      if (type == OIIO::TypeDesc::UNKNOWN) spec.channelformats = types;
      spec.attribute("compression", compression);
      auto out = OIIO::ImageOutput::create(path);
      ASSERT_TRUE(out && out->open(path, spec));
      ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, picture.data()));
      ASSERT_TRUE(out->close());
      std::vector<float> want(picture.size());
      auto in = OIIO::ImageInput::open(path);
      ASSERT_TRUE(in && in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, want.data()));
      FloatImage img;
      ASSERT_TRUE(read_float_frame(path, {}, img).ok()) << compression;
      ASSERT_EQ(img.pixel_count() * 3, want.size());
      for (size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(img.rgb[i], want[i]) << compression << " " << type.c_str() << " sample " << i;
    }
}

TEST(FloatFrames, FloatAndUintChannelsAreRead) {
  for (OIIO::TypeDesc type :
       {OIIO::TypeDesc(OIIO::TypeDesc::FLOAT), OIIO::TypeDesc(OIIO::TypeDesc::UINT)}) {
    ExrFile f;
    f.type = type;
    const std::string path = test::temp_path("frame-typed.exr");
    write_exr(path, f);
    FloatImage img;
    FloatFrameInfo info;
    ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok()) << type.c_str();
    EXPECT_EQ(info.pixel_type, std::string(type.c_str()));
    if (type == OIIO::TypeDesc::FLOAT) {
      EXPECT_EQ(img.rgb[3 * 7 + 1], value_of(1, 7));
    }
  }
}

TEST(FloatFrames, BlenderLayersByDefaultAndByName) {
  ExrFile f;
  f.channels = {"ViewLayer.Combined.A",
                "ViewLayer.Combined.B",
                "ViewLayer.Combined.G",
                "ViewLayer.Combined.R",
                "ViewLayer.Depth.Z",
                "Mist.B",
                "Mist.G",
                "Mist.R"};
  f.type = OIIO::TypeDesc::FLOAT;
  const std::string path = test::temp_path("frame-layers.exr");
  write_exr(path, f);
  FloatImage img;
  FloatFrameInfo info;
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  EXPECT_EQ(info.layer, "ViewLayer.Combined");
  // The file's channel order is as written here (alphabetical, as OpenEXR keeps it): R is 3.
  const size_t px = 11;
  EXPECT_EQ(img.rgb[3 * px + 0], value_of(3, px));
  EXPECT_EQ(img.rgb[3 * px + 1], value_of(2, px));
  EXPECT_EQ(img.rgb[3 * px + 2], value_of(1, px));
  FloatReadOptions mist;
  mist.layer = "Mist";
  ASSERT_TRUE(read_float_frame(path, mist, img, &info).ok());
  EXPECT_EQ(info.layer, "Mist");
  EXPECT_EQ(img.rgb[3 * px + 0], value_of(7, px));
  FloatReadOptions missing;
  missing.layer = "ViewLayer.Normal";
  const auto r = read_float_frame(path, missing, img);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no layer 'ViewLayer.Normal'"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("ViewLayer.Combined"), std::string::npos) << r.error().message;
}

TEST(FloatFrames, LuminanceOnlyIsGrey) {
  ExrFile f;
  f.channels = {"Y"};
  const std::string path = test::temp_path("frame-y.exr");
  write_exr(path, f);
  FloatImage img;
  FloatFrameInfo info;
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  EXPECT_EQ(info.channels, "Y");
  EXPECT_EQ(img.rgb[30], img.rgb[31]);
  EXPECT_EQ(img.rgb[30], img.rgb[32]);
  EXPECT_EQ(img.rgb[30], as_half(value_of(0, 10)));
}

// A file whose data window (w x h from x, y) is not its display window (full_w x full_h).
ExrFile windowed(int w, int h, int x, int y, int full_w, int full_h) {
  ExrFile f;
  f.width = w;
  f.height = h;
  f.x = x;
  f.y = y;
  f.full_w = full_w;
  f.full_h = full_h;
  return f;
}

// Writes `f` as `name` and reads it back: the display window's size, placed.
void read_windowed(const ExrFile& f, const std::string& name, FloatImage& img) {
  const std::string path = test::temp_path(name);
  write_exr(path, f);
  FloatFrameInfo info;
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  ASSERT_EQ(img.width, f.full_w);
  ASSERT_EQ(img.height, f.full_h);
  EXPECT_TRUE(info.data_window_placed);
}

TEST(FloatFrames, TheDataWindowIsPlacedInTheDisplayWindowWithBlackAround) {
  ExrFile f = windowed(10, 6, 5, 3, 32, 16);
  f.type = OIIO::TypeDesc::FLOAT;
  FloatImage img;
  ASSERT_NO_FATAL_FAILURE(read_windowed(f, "frame-window.exr", img));
  EXPECT_EQ(img.row(0)[0], 0.0f);
  EXPECT_EQ(img.row(2)[3 * 5], 0.0f);
  EXPECT_EQ(img.row(3)[3 * 4], 0.0f);
  EXPECT_EQ(img.row(3)[3 * 5], value_of(0, 0));                // the data window's first pixel
  EXPECT_EQ(img.row(8)[3 * 14 + 2], value_of(2, 5 * 10 + 9));  // its last
  EXPECT_EQ(img.row(9)[3 * 14], 0.0f);
}

TEST(FloatFrames, ADataWindowBeyondTheDisplayWindowIsCutToIt) {
  FloatImage img;  // half: 24 x 12 from (-3, -2), over a 16 x 8 display window
  ASSERT_NO_FATAL_FAILURE(
      read_windowed(windowed(24, 12, -3, -2, 16, 8), "frame-window-beyond.exr", img));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(img.row(y)[3 * x + c], as_half(value_of(c, size_t(y + 2) * 24 + size_t(x + 3))))
            << x << ", " << y;
}

TEST(FloatFrames, LuminanceChromaFilesAreColourAgain) {
  // OpenEXR's RGBA-to-YCA encoding (Y full size, RY and BY at half size both ways) of a smooth
  // colour ramp: read back as colour, near the ramp, not as grey.
  const int w = 64, h = 32;
  std::vector<Imf::Rgba> ramp(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      ramp[size_t(y) * w + size_t(x)] =
          Imf::Rgba(0.2f + 0.02f * float(x), 0.5f, 1.5f - 0.01f * float(x) + 0.01f * float(y), 1);
  const std::string path = test::temp_path("frame-yc.exr");
  {
    Imf::RgbaOutputFile out(path.c_str(), Imf::Header(w, h), Imf::WRITE_YC);
    out.setFrameBuffer(ramp.data(), 1, size_t(w));
    out.writePixels(h);
  }
  FloatImage img;
  FloatFrameInfo info;
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  EXPECT_EQ(info.channels, "Y, RY, BY");
  ASSERT_EQ(img.width, w);
  double worst = 0;
  for (int y = 7; y < h - 7; ++y)  // the chroma filter's 13 taps reach 6 pixels from the edges
    for (int x = 7; x < w - 7; ++x)
      for (int c = 0; c < 3; ++c) {
        const Imf::Rgba& p = ramp[size_t(y) * w + size_t(x)];
        const double want = double(c == 0 ? float(p.r) : c == 1 ? float(p.g) : float(p.b));
        worst = std::max(worst, std::fabs(double(img.row(y)[3 * x + c]) - want) / want);
      }
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(img.row(10)[3 * 5 + 2], 1.5f * img.row(10)[3 * 5 + 0]);  // blue, not grey
}

TEST(FloatFrames, Ap0PrimariesAreConvertedToRec709) {
  // ACES2065-1: AP0 primaries and the ACES white (about D60).
  const float ap0[8] = {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f};
  ColorMatrix m;
  ASSERT_TRUE(
      to_rec709_matrix({ap0[0], ap0[1], ap0[2], ap0[3], ap0[4], ap0[5], ap0[6], ap0[7]}, m));
  // The ACES white is Rec.709's white after the adaptation; and the matrix is the one
  // published for ACES2065-1 to linear Rec.709 with Bradford (colour-science).
  const ColorMatrix published = {2.52169,  -1.13413, -0.38756, -0.27648, 1.37272,
                                 -0.09624, -0.01538, -0.15298, 1.16835};
  for (int i = 0; i < 3; ++i) {
    const size_t r = 3 * size_t(i);
    EXPECT_NEAR(m[r] + m[r + 1] + m[r + 2], 1.0, 1e-6) << "row " << i;
    for (size_t j = 0; j < 3; ++j) EXPECT_NEAR(m[r + j], published[r + j], 2e-3) << i << "," << j;
  }
  ExrFile f;
  f.type = OIIO::TypeDesc::FLOAT;
  f.chromaticities = ap0;
  const std::string path = test::temp_path("frame-ap0.exr");
  write_exr(path, f);
  FloatImage img;
  FloatFrameInfo info;
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  EXPECT_TRUE(info.primaries_converted);
  const size_t px = 3;
  float want[3] = {value_of(0, px), value_of(1, px), value_of(2, px)};
  apply_in_place(to_float(m), want, 1);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(img.rgb[3 * px + c], want[c]);
  const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  f.chromaticities = rec709;
  write_exr(path, f);
  ASSERT_TRUE(read_float_frame(path, {}, img, &info).ok());
  EXPECT_FALSE(info.primaries_converted);
  EXPECT_EQ(img.rgb[3 * px], value_of(0, px));
}

TEST(FloatFrames, BadFilesGetAOneLineErrorNamingTheFile) {
  ExrFile f;
  const std::string good = test::temp_path("frame-good.exr");
  write_exr(good, f);
  FloatImage img;
  FloatReadOptions small;
  small.max_pixels = 100;
  auto r = read_float_frame(good, small, img);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::limit);
  EXPECT_NE(r.error().message.find(good), std::string::npos);

  std::ifstream in(good, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string truncated = test::temp_path("frame-truncated.exr");
  std::ofstream(truncated, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  const std::string magic = test::temp_path("frame-magic.exr");
  std::vector<char> wrong = bytes;
  wrong[0] = 'X';
  std::ofstream(magic, std::ios::binary).write(wrong.data(), std::streamsize(wrong.size()));
  const std::string colourless = test::temp_path("frame-depth.exr");
  ExrFile depth;
  depth.channels = {"Z"};
  write_exr(colourless, depth);
  // The chunks' compressed data overwritten from `from` (of the file's size) on: ZIP and PIZ
  // (each undone by the chunk reader), B44 (by OpenEXR's C++ API).
  auto corrupted = [&](const std::string& compression, double from) {
    ExrFile c;
    c.compression = compression;
    const std::string path = test::temp_path("frame-corrupt-" + compression + ".exr");
    write_exr(path, c);
    std::ifstream file(path, std::ios::binary);
    std::vector<char> b((std::istreambuf_iterator<char>(file)), {});
    for (size_t i = size_t(double(b.size()) * from); i < b.size(); ++i) b[i] = char(0xA5 ^ int(i));
    std::ofstream(path, std::ios::binary).write(b.data(), std::streamsize(b.size()));
    return path;
  };
  // A tall PIZ frame cut after two thirds: its chunk table is whole, its last chunks are
  // recorded past the end.
  ExrFile tall;
  tall.compression = "piz";
  tall.height = 400;
  const std::string tall_path = test::temp_path("frame-tall-piz.exr");
  write_exr(tall_path, tall);
  std::ifstream tall_in(tall_path, std::ios::binary);
  std::vector<char> tall_bytes((std::istreambuf_iterator<char>(tall_in)), {});
  const std::string tall_cut = test::temp_path("frame-tall-piz-cut.exr");
  std::ofstream(tall_cut, std::ios::binary)
      .write(tall_bytes.data(), std::streamsize(tall_bytes.size() * 2 / 3));
  const std::pair<std::string, ErrorCode> cases[] = {{truncated, ErrorCode::truncated},
                                                     {tall_cut, ErrorCode::truncated},
                                                     {magic, ErrorCode::format},
                                                     {colourless, ErrorCode::format},
                                                     {corrupted("zip", 0.95), ErrorCode::corrupt},
                                                     {corrupted("piz", 0.6), ErrorCode::corrupt},
                                                     {corrupted("b44", 0.6), ErrorCode::corrupt}};
  for (const auto& [bad, reason] : cases) {
    r = read_float_frame(bad, {}, img);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().code, reason) << r.error().message;
    EXPECT_NE(r.error().message.find(bad), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
  }
}

TEST(FloatFrames, AFrameOfAnotherSizeThanTheSequencesIsRefusedBeforeItsPixelsAreRead) {
  ExrFile f;
  const std::string exr = test::temp_path("frame-other-size.exr");
  write_exr(exr, f);
  // Cut short, so that reading its pixels would fail as truncated: the size is refused first.
  std::ifstream in(exr, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string cut = test::temp_path("frame-other-size-cut.exr");
  std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  const std::string tif = test::temp_path("frame-other-size.tif");
  FloatImage picture;
  picture.resize(f.width, f.height);
  ASSERT_TRUE(write_float_image(tif, picture).ok());
  FloatImage img;
  FloatReadOptions sequence;
  sequence.sequence_width = f.width;
  sequence.sequence_height = f.height;
  for (const std::string& path : {exr, tif})
    EXPECT_TRUE(read_float_frame(path, sequence, img).ok());
  for (const auto& [w, h] : {std::pair{f.width + 1, f.height}, std::pair{f.width, f.height - 1}}) {
    sequence.sequence_width = w;
    sequence.sequence_height = h;
    for (const std::string& path : {exr, cut, tif}) {
      auto r = read_float_frame(path, sequence, img);
      ASSERT_FALSE(r.ok()) << path;
      EXPECT_EQ(r.error().code, ErrorCode::size) << r.error().message;
      EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error().message;
      EXPECT_NE(r.error().message.find(fmt::format("{} x {}", w, h)), std::string::npos)
          << r.error().message;
    }
  }
  EXPECT_EQ(read_float_frame(cut, {}, img).error().code, ErrorCode::truncated);
}

}  // namespace
}  // namespace hdrcast
