// Frame formats by extension, a folder's frames of one format, and an OpenEXR header's size.
#include "scene/frame_format.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/scene_library.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

// An OpenEXR header as a writer lays it out: magic, version, then attributes (name, type,
// size, value), the displayWindow among them, and a 0 that ends them.
std::vector<uint8_t> exr_header(int w, int h) {
  std::vector<uint8_t> b = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0};
  const auto add_int = [&](int32_t v) {
    for (int k = 0; k < 4; ++k) b.push_back(uint8_t(uint32_t(v) >> (8 * k)));
  };
  const auto add_attribute = [&](const std::string& name, const std::string& type,
                                 const std::vector<int32_t>& ints) {
    b.insert(b.end(), name.begin(), name.end());
    b.push_back(0);
    b.insert(b.end(), type.begin(), type.end());
    b.push_back(0);
    add_int(int32_t(4 * ints.size()));
    for (int32_t v : ints) add_int(v);
  };
  add_attribute("compression", "compression", {});  // an attribute of no value, passed over
  add_attribute("dataWindow", "box2i", {0, 0, 3, 3});
  add_attribute("displayWindow", "box2i", {10, 20, 10 + w - 1, 20 + h - 1});
  b.push_back(0);
  return b;
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

TEST(FrameFormat, IsToldByTheExtensionInAnyCase) {
  EXPECT_EQ(frame_format_of("a/0001.hdr"), FrameFormat::rgbe);
  EXPECT_EQ(frame_format_of("a/0001.EXR"), FrameFormat::openexr);
  EXPECT_EQ(frame_format_of("x.pfm"), FrameFormat::pfm);
  EXPECT_EQ(frame_format_of("x.Tiff"), FrameFormat::tiff);
  EXPECT_FALSE(frame_format_of("x.png"));
  EXPECT_FALSE(frame_format_of("scene.json"));
  EXPECT_TRUE(is_eight_bit_picture("x.JPG"));
  EXPECT_FALSE(is_eight_bit_picture("x.exr"));
  EXPECT_NE(not_a_frame_message("x.png").find("8-bit"), std::string::npos);
}

TEST(FrameFormat, AFolderIsFramesOfOneFormat) {
  const std::string dir = test::temp_path("formats");
  fs::create_directories(dir);
  for (const char* name : {"0002.exr", "0000.exr", "0001.exr", "notes.txt", "thumb.png"})
    std::ofstream(dir + "/" + name) << "x";
  auto files = frame_files_of_folder(dir);
  ASSERT_TRUE(files.ok()) << files.error().message;
  ASSERT_EQ(files->size(), 3u);
  EXPECT_EQ(fs::path((*files)[0]).filename(), "0000.exr");
  std::ofstream(dir + "/0003.hdr") << "x";
  files = frame_files_of_folder(dir);
  ASSERT_FALSE(files.ok());
  EXPECT_NE(files.error().message.find("mixes"), std::string::npos) << files.error().message;
  const std::string pictures = test::temp_path("pictures");
  fs::create_directories(pictures);
  std::ofstream(pictures + "/a.jpg") << "x";
  files = frame_files_of_folder(pictures);
  ASSERT_FALSE(files.ok());
  EXPECT_NE(files.error().message.find("8-bit"), std::string::npos) << files.error().message;
}

TEST(FrameFormat, AnExrHeaderGivesItsDisplaySize) {
  const auto head = exr_header(1920, 1080);
  const auto size = exr_display_size(head);
  ASSERT_TRUE(size);
  EXPECT_EQ(*size, std::pair(1920, 1080));
  for (size_t cut : {size_t(3), size_t(20), head.size() - 10})
    EXPECT_FALSE(exr_display_size(std::vector<uint8_t>(head.begin(), head.begin() + long(cut))))
        << cut;
  auto wrong = head;
  wrong[0] = 0;
  EXPECT_FALSE(exr_display_size(wrong));
}

TEST(FrameFormat, ALibraryFolderOfExrSequencesListsThemWithTheirSize) {
  const std::string lib = test::temp_path("exr-library");
  fs::create_directories(lib + "/shot-a");
  fs::create_directories(lib + "/shot-b");
  for (int i = 0; i < 3; ++i)
    write_bytes(fmt::format("{}/shot-a/{:04d}.exr", lib, i), exr_header(64, 32));
  write_bytes(lib + "/shot-b/0000.exr", exr_header(16, 8));
  auto library = load_scene_library({lib});
  ASSERT_TRUE(library.ok()) << library.error().message;
  ASSERT_EQ(library->scenes.size(), 2u);
  EXPECT_EQ(library->scenes[0].name, "shot-a");
  EXPECT_EQ(library->scenes[0].frame_count, 3u);
  EXPECT_EQ(library->scenes[0].width, 64);
  EXPECT_EQ(library->scenes[0].height, 32);
  EXPECT_EQ(library->scenes[1].width, 16);
}

}  // namespace
}  // namespace hdrcast
