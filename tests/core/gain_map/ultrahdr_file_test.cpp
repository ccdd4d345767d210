// Ultra HDR files: assembled from two TurboJPEG images and split again, the MPF index and the
// metadata read back, every malformed file refused by name and byte, and (where Debian's
// exiftool is installed: scripts/test installs it) an independent reader's view of the file.
#include "gain_map/ultrahdr_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.h"

namespace hdrcast {
namespace {

// A JPEG of w x h: colour stripes, or a grey ramp.
std::vector<uint8_t> test_jpeg(int w, int h, bool grey) {
  const int channels = grey ? 1 : 3;
  std::vector<uint8_t> pixels(size_t(w) * size_t(h) * size_t(channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        pixels[size_t((y * w + x) * channels + c)] = uint8_t((x * 255 / w + c * 80 + y) & 255);
  tjhandle tj = tjInitCompress();
  unsigned char* out = nullptr;
  unsigned long size = 0;
  EXPECT_EQ(tjCompress2(tj, pixels.data(), w, 0, h, grey ? TJPF_GRAY : TJPF_RGB, &out, &size,
                        grey ? TJSAMP_GRAY : TJSAMP_420, 90, 0),
            0);
  std::vector<uint8_t> jpeg(out, out + size);
  tjFree(out);
  tjDestroy(tj);
  return jpeg;
}

// Width and height of a JPEG that decodes whole; {0, 0} otherwise.
std::pair<int, int> decoded_size(std::span<const uint8_t> jpeg) {
  int w = 0, h = 0;
  return test::decode_jpeg_rgb(jpeg, w, h).empty() ? std::make_pair(0, 0) : std::make_pair(w, h);
}

GainMapMetadata sample_metadata() {
  GainMapMetadata m;
  m.min_log2 = -0.25;
  m.max_log2 = 3.375;
  m.gamma = 1.0;
  m.offset_sdr = 1.0 / 64;
  m.offset_hdr = 1.0 / 64;
  m.capacity_min_log2 = 0;
  m.capacity_max_log2 = 3.375;
  return m;
}

void expect_same(const GainMapMetadata& a, const GainMapMetadata& b) {
  EXPECT_NEAR(a.min_log2, b.min_log2, 1e-6);
  EXPECT_NEAR(a.max_log2, b.max_log2, 1e-6);
  EXPECT_NEAR(a.gamma, b.gamma, 1e-6);
  EXPECT_NEAR(a.offset_sdr, b.offset_sdr, 1e-6);
  EXPECT_NEAR(a.offset_hdr, b.offset_hdr, 1e-6);
  EXPECT_NEAR(a.capacity_min_log2, b.capacity_min_log2, 1e-6);
  EXPECT_NEAR(a.capacity_max_log2, b.capacity_max_log2, 1e-6);
}

TEST(UltraHdrFile, BothImagesAndTheMetadataComeBackFromTheFile) {
  const auto primary = test_jpeg(64, 32, false), map = test_jpeg(16, 8, true);
  auto file = assemble_ultrahdr(primary, map, sample_metadata());
  ASSERT_TRUE(file.ok()) << file.error().message;
  auto parts = split_ultrahdr(*file);
  ASSERT_TRUE(parts.ok()) << parts.error().message;
  EXPECT_EQ(decoded_size(parts->primary), std::make_pair(64, 32));
  EXPECT_EQ(decoded_size(parts->gain_map), std::make_pair(16, 8));
  // Every decoder shows the file as its primary image.
  EXPECT_EQ(decoded_size(*file), std::make_pair(64, 32));
  // The images follow each other and fill the file.
  EXPECT_EQ(parts->gain_map_offset, parts->primary.size());
  EXPECT_EQ(parts->primary.size() + parts->gain_map.size(), file->size());
  // Each keeps its own coded data: the original scans are inside, byte for byte.
  const std::vector<uint8_t> tail(primary.end() - 100, primary.end());
  EXPECT_TRUE(std::equal(tail.begin(), tail.end(), parts->primary.end() - 100));
  EXPECT_TRUE(std::equal(map.end() - 100, map.end(), parts->gain_map.end() - 100));
  expect_same(parts->metadata, sample_metadata());
  // The XMP: the directory gives the gain map's length; the gain map's fields as written.
  EXPECT_NE(
      parts->primary_xmp.find("Item:Length=\"" + std::to_string(parts->gain_map.size()) + "\""),
      std::string::npos)
      << parts->primary_xmp;
  EXPECT_NE(parts->primary_xmp.find("hdrgm:Version=\"1.0\""), std::string::npos);
  for (const char* field : {"hdrgm:GainMapMin=\"-0.25\"", "hdrgm:GainMapMax=\"3.375\"",
                            "hdrgm:Gamma=\"1\"", "hdrgm:OffsetSDR=\"0.015625\"",
                            "hdrgm:HDRCapacityMax=\"3.375\"", "hdrgm:BaseRenditionIsHDR=\"False\""})
    EXPECT_NE(parts->gain_map_xmp.find(field), std::string::npos) << field;
}

// The markers of the segments of the image starting at `at`, up to its first scan.
std::vector<uint8_t> segment_markers(std::span<const uint8_t> file, size_t at) {
  std::vector<uint8_t> markers;
  at += 2;
  while (at + 4 <= file.size() && file[at] == 0xFF && file[at + 1] != 0xDA) {
    markers.push_back(file[at + 1]);
    at += 2 + ((size_t(file[at + 2]) << 8) | file[at + 3]);
  }
  return markers;
}

TEST(UltraHdrFile, EachImageKeepsItsJfifSegmentRightAfterItsStart) {
  const auto primary = test_jpeg(64, 32, false), map = test_jpeg(16, 8, true);
  ASSERT_EQ(segment_markers(primary, 0).front(), 0xE0) << "TurboJPEG writes a JFIF APP0";
  const auto file = *assemble_ultrahdr(primary, map, sample_metadata());
  const auto parts = *split_ultrahdr(file);
  // JFIF: APP0 right after SOI; then the XMP (APP1), the ISO version and the MPF index (APP2).
  const auto head = segment_markers(file, 0);
  ASSERT_GE(head.size(), 4u);
  EXPECT_EQ(std::vector<uint8_t>(head.begin(), head.begin() + 4),
            (std::vector<uint8_t>{0xE0, 0xE1, 0xE2, 0xE2}));
  EXPECT_EQ(std::count(head.begin(), head.end(), 0xE0), 1) << "one APP0, not two";
  const auto map_head = segment_markers(file, parts.gain_map_offset);
  ASSERT_GE(map_head.size(), 3u);
  EXPECT_EQ(std::vector<uint8_t>(map_head.begin(), map_head.begin() + 3),
            (std::vector<uint8_t>{0xE0, 0xE1, 0xE2}));
  // A primary image without APP0 gets none: the added segments follow the SOI.
  std::vector<uint8_t> bare = {0xFF, 0xD8};
  const size_t app0_end = 4 + ((size_t(primary[4]) << 8) | primary[5]);
  bare.insert(bare.end(), primary.begin() + ptrdiff_t(app0_end), primary.end());
  const auto without = *assemble_ultrahdr(bare, map, sample_metadata());
  EXPECT_EQ(segment_markers(without, 0).front(), 0xE1);
  EXPECT_EQ(decoded_size(without), std::make_pair(64, 32));
  EXPECT_EQ(split_ultrahdr(without)->gain_map.size(), parts.gain_map.size());
}

TEST(UltraHdrFile, TheIsoBlockReadsBackInEitherFormAndRefusesWhatIsWrong) {
  GainMapMetadata m = sample_metadata();
  m.gamma = 0.8;
  m.offset_hdr = -0.03125;
  const auto block = iso_gain_map_block(m);
  ASSERT_EQ(block.size(), 2u + 2 + 1 + 4 + 4 + 4 + 5 * 4);
  auto back = parse_iso_gain_map_block(block);
  ASSERT_TRUE(back.ok()) << back.error().message;
  expect_same(*back, m);
  // Every block cut short is refused with the byte it stopped at.
  for (size_t n = 0; n < block.size(); ++n) {
    auto cut = parse_iso_gain_map_block(std::span(block).first(n));
    ASSERT_FALSE(cut.ok()) << n;
    EXPECT_NE(cut.error().message.find("byte"), std::string::npos) << cut.error().message;
  }
  auto with = [&](size_t at, uint8_t v) {
    auto b = block;
    b[at] = v;
    return parse_iso_gain_map_block(b);
  };
  EXPECT_FALSE(with(1, 1).ok()) << "a minimum version above 0";
  EXPECT_FALSE(with(4, block[4] | 4).ok()) << "the backward direction (an HDR base)";
  auto zero = block;
  std::fill(zero.begin() + 5, zero.begin() + 9, 0);  // the common denominator
  EXPECT_FALSE(parse_iso_gain_map_block(zero).ok());
  // The form with a denominator per value (as other writers may choose), three channels.
  std::vector<uint8_t> own = {0, 0, 0, 0, 0x80 | 0x40};
  auto put = [&own](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) own.push_back(uint8_t(v >> s));
  };
  put(0), put(1), put(7), put(2);  // headrooms 0 and 3.5
  for (int c = 0; c < 3; ++c) {
    put(uint32_t(-1)), put(4);  // min -0.25
    put(27), put(8);            // max 3.375
    put(1), put(1);             // gamma 1
    put(1), put(64);            // offsets 1/64
    put(1), put(64);
  }
  auto other = parse_iso_gain_map_block(own);
  ASSERT_TRUE(other.ok()) << other.error().message;
  EXPECT_DOUBLE_EQ(other->min_log2, -0.25);
  EXPECT_DOUBLE_EQ(other->max_log2, 3.375);
  EXPECT_DOUBLE_EQ(other->capacity_max_log2, 3.5);
  EXPECT_DOUBLE_EQ(other->offset_sdr, 1.0 / 64);
}

TEST(UltraHdrFile, MetadataThatCannotBeWrittenIsRefusedByName) {
  const auto primary = test_jpeg(16, 16, false), map = test_jpeg(4, 4, true);
  auto refused = [&](auto change, const char* word) {
    GainMapMetadata m = sample_metadata();
    change(m);
    auto r = assemble_ultrahdr(primary, map, m);
    ASSERT_FALSE(r.ok()) << word;
    EXPECT_NE(r.error().message.find(word), std::string::npos) << r.error().message;
  };
  refused([](GainMapMetadata& m) { m.max_log2 = m.min_log2; }, "GainMapMax");
  refused([](GainMapMetadata& m) { m.gamma = 0; }, "Gamma");
  refused([](GainMapMetadata& m) { m.max_log2 = NAN; }, "finite");
  refused([](GainMapMetadata& m) { m.offset_sdr = 2; }, "OffsetSDR");
  refused([](GainMapMetadata& m) { m.capacity_max_log2 = -1; }, "HDRCapacityMin");
  auto not_jpeg = assemble_ultrahdr(std::vector<uint8_t>(100, 7), map, sample_metadata());
  ASSERT_FALSE(not_jpeg.ok());
  EXPECT_NE(not_jpeg.error().message.find("primary image is no JPEG"), std::string::npos);
}

TEST(UltraHdrFile, FilesThatAreNotOneAreRefusedWithThePlace) {
  const auto primary = test_jpeg(64, 32, false), map = test_jpeg(16, 8, true);
  auto plain = split_ultrahdr(primary);
  ASSERT_FALSE(plain.ok());
  EXPECT_NE(plain.error().message.find("no MPF index"), std::string::npos);
  auto file = *assemble_ultrahdr(primary, map, sample_metadata());
  // Cut anywhere: an error, never a read past the end (the sanitizers watch).
  for (size_t n = 0; n < file.size(); n += 7) {
    auto cut = split_ultrahdr(std::span(file).first(n));
    EXPECT_FALSE(cut.ok()) << "cut at " << n;
  }
  // An MPF index whose gain map lies past the file: the second entry's offset (the TIFF header
  // follows "MPF\0"; the entries start 50 bytes into it, 16 each, the offset 8 into one).
  auto bad = file;
  const auto mpf = std::search(bad.begin(), bad.end(), std::begin("MPF"), std::end("MPF"));
  ASSERT_NE(mpf, bad.end());
  const size_t offset_at = size_t(mpf - bad.begin()) + 4 + 50 + 16 + 8;
  bad[offset_at] = 0x7F;
  auto past = split_ultrahdr(bad);
  ASSERT_FALSE(past.ok());
  EXPECT_NE(past.error().message.find("do not lie within"), std::string::npos)
      << past.error().message;
}

// Debian's exiftool, an independent reader: the MPF images with their sizes and offsets, and
// the gain map's hdrgm fields.
TEST(UltraHdrFile, ExiftoolListsTheImagesAndTheFields) {
  if (std::system("exiftool -ver > /dev/null 2>&1") != 0) {
    if (std::getenv("HDRCAST_REQUIRE_EXIFTOOL")) FAIL() << "exiftool is not installed";
    GTEST_SKIP() << "no exiftool (scripts/test installs libimage-exiftool-perl)";
  }
  const auto primary = test_jpeg(64, 32, false), map = test_jpeg(16, 8, true);
  const auto file = *assemble_ultrahdr(primary, map, sample_metadata());
  const auto parts = *split_ultrahdr(file);
  const std::string path = test::temp_path("ultrahdr.jpg"), out = test::temp_path("exif.json");
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), std::streamsize(file.size()));
  const int status =
      std::system(("exiftool -j -a -G1 -ee " + path + " > " + out + " 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << test::read_file_text(out);
  const auto all = nlohmann::json::parse(test::read_file_text(out), nullptr, false);
  ASSERT_TRUE(all.is_array() && !all.empty()) << test::read_file_text(out);
  const auto& tags = all[0];
  const std::string text = tags.dump(1);
  EXPECT_EQ(tags.value("MPF0:NumberOfImages", 0), 2) << text;
  EXPECT_EQ(tags.value("MPImage1:MPImageType", ""), "Baseline MP Primary Image") << text;
  EXPECT_EQ(tags.value("MPImage1:MPImageStart", -1), 0) << text;
  EXPECT_EQ(tags.value("MPImage1:MPImageLength", 0), int(parts.primary.size())) << text;
  EXPECT_EQ(tags.value("MPImage2:MPImageFormat", ""), "JPEG") << text;
  EXPECT_EQ(tags.value("MPImage2:MPImageLength", 0), int(parts.gain_map.size())) << text;
  EXPECT_EQ(tags.value("MPImage2:MPImageStart", 0), int(parts.gain_map_offset)) << text;
  EXPECT_EQ(tags.value("XMP-Container:DirectoryItemLength", 0), int(parts.gain_map.size())) << text;
  // The gain map's own XMP (exiftool reads the second image with -ee).
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:GainMapMin", 0.0), -0.25) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:GainMapMax", 0.0), 3.375) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:Gamma", 0.0), 1.0) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:OffsetSDR", 0.0), 1.0 / 64) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:OffsetHDR", 0.0), 1.0 / 64) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:HDRCapacityMin", -1.0), 0.0) << text;
  EXPECT_DOUBLE_EQ(tags.value("XMP-hdrgm:HDRCapacityMax", 0.0), 3.375) << text;
  EXPECT_EQ(tags.value("XMP-hdrgm:BaseRenditionIsHDR", true), false) << text;
  // exiftool's own check of the file's structure: nothing but the ISO 21496-1 APP2 segment,
  // which Debian 12's exiftool (12.57) does not know yet.
  const std::string check = test::temp_path("validate.txt");
  ASSERT_EQ(std::system(("exiftool -validate -warning -a " + path + " > " + check).c_str()), 0);
  std::istringstream lines(test::read_file_text(check));
  std::string line;
  int warnings = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("Warning", 0) != 0) continue;
    ++warnings;
    EXPECT_NE(line.find("Unknown APP2 segment"), std::string::npos) << line;
  }
  EXPECT_LE(warnings, 1) << test::read_file_text(check);
}

}  // namespace
}  // namespace hdrcast
