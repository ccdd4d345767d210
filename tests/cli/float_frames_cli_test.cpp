// Sequences of OpenEXR frames played as RGBE sequences are: a folder, a pattern, an envmap
// scene, a followed folder's bad frame; folders that mix formats and 8-bit pictures refused.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

// The JPEGs a render wrote, in order.
std::vector<std::string> rendered_frames(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  std::vector<std::string> out;
  for (const std::string& n : names) out.push_back(test::read_file_text(n));
  return out;
}

// `count` random RGBE frames in `rgbe_dir` and the same pictures as float OpenEXR in `exr_dir`
// (as `hdrcast decode` writes them: the decoded floats exactly).
void write_twin_sequences(const std::string& rgbe_dir, const std::string& exr_dir, int count) {
  ASSERT_TRUE(test::write_random_sequence(rgbe_dir, 64, 32, count));
  fs::create_directories(exr_dir);
  for (int i = 0; i < count; ++i) {
    const std::string name = fmt::format("{:04d}", i);
    const auto r = test::run_hdrcast_command("decode " + rgbe_dir + "/" + name + ".hdr --out " +
                                             exr_dir + "/" + name + ".exr");
    ASSERT_EQ(r.code, 0) << r.err;
  }
}

TEST(FloatFrameSequences, AnExrFolderAndPatternPlayAsTheirRgbeTwinOnEveryKernel) {
  const std::string rgbe = test::temp_path("twin-rgbe"), exr = test::temp_path("twin-exr");
  write_twin_sequences(rgbe, exr, 3);
  int kernels_run = 0;
  for (const char* kernel : {"scalar", "sse2", "avx2", "avx512"}) {
    const std::string a = test::temp_path(std::string("twin-out-rgbe-") + kernel);
    const std::string b = test::temp_path(std::string("twin-out-exr-") + kernel);
    const std::string c = test::temp_path(std::string("twin-out-pattern-") + kernel);
    const std::string common = std::string(" --frames 5 --kernel ") + kernel + " --out ";
    const auto ra = test::run_hdrcast_command("render " + rgbe + common + a);
    if (ra.code == 2 && ra.err.find("lacks") != std::string::npos) continue;  // not this CPU
    ASSERT_EQ(ra.code, 0) << ra.err;
    const auto rb = test::run_hdrcast_command("render " + exr + common + b);
    ASSERT_EQ(rb.code, 0) << rb.err;
    EXPECT_NE(rb.err.find("frames: OpenEXR float as float"), std::string::npos) << rb.err;
    const auto rc = test::run_hdrcast_command("render " + exr + "/%04d.exr" + common + c);
    ASSERT_EQ(rc.code, 0) << rc.err;
    const auto from_rgbe = rendered_frames(a);
    ASSERT_EQ(from_rgbe.size(), 5u);
    EXPECT_TRUE(rendered_frames(b) == from_rgbe) << kernel << ": the EXR folder's JPEGs differ";
    EXPECT_TRUE(rendered_frames(c) == from_rgbe) << kernel << ": the EXR pattern's JPEGs differ";
    ++kernels_run;
  }
  EXPECT_GE(kernels_run, 3);
}

TEST(FloatFrameSequences, OneFileRendersTheFramesAskedForAndEnds) {
  // A one-frame source is held; with a fixed exposure every frame is the same, and render
  // used to wait for a changed one without end. Both formats, both adaptations.
  const std::string rgbe = test::temp_path("one-rgbe"), exr = test::temp_path("one-exr");
  write_twin_sequences(rgbe, exr, 1);
  const std::string half = exr + "/half.exr";
  const auto made = test::run_hdrcast_command("decode " + rgbe + "/0000.hdr --out " + half +
                                              " --half --compression piz");
  ASSERT_EQ(made.code, 0) << made.err;
  for (const std::string& file : {rgbe + "/0000.hdr", exr + "/0000.exr", half})
    for (const char* adapt : {"none", "exp"}) {
      const std::string out = test::temp_path(fmt::format("one-out-{}", adapt));
      fs::remove_all(out);
      const auto r = test::run_hdrcast_command("render " + file + " --frames 4 --adapt " + adapt +
                                               " --out " + out);
      ASSERT_EQ(r.code, 0) << file << " " << adapt << ": " << r.err;
      EXPECT_EQ(rendered_frames(out).size(), 4u) << file << " " << adapt;
      if (file == half) {
        EXPECT_NE(r.err.find("frames: OpenEXR half as float"), std::string::npos) << r.err;
      }
    }
}

TEST(FloatFrameSequences, AnEnvmapSceneOnAnExrEnvironmentIsItsRgbeTwin) {
  // A real environment (the generated sky), not random bytes: the cube map's texels are RGBE,
  // so the EXR's floats are encoded again, and only a picture in Radiance's normal form comes
  // back as the same bytes.
  const std::string generated = test::temp_path("env-generated");
  const auto g = test::run_hdrcast_command("generate sky-day --out " + generated +
                                           " --size 128x64 --frames 1");
  ASSERT_EQ(g.code, 0) << g.err;
  const std::string rgbe = generated + "/sky-day", exr = test::temp_path("env-exr");
  fs::create_directories(exr);
  const auto d =
      test::run_hdrcast_command("decode " + rgbe + "/0000.hdr --out " + exr + "/0000.exr");
  ASSERT_EQ(d.code, 0) << d.err;
  std::vector<std::string> outs;
  for (const std::string& frame : {rgbe + "/0000.hdr", exr + "/0000.exr"}) {
    const std::string scene = test::temp_path("env-scene.json");
    std::ofstream(scene) << "{\"name\": \"env\", \"frames\": \"" << frame
                         << "\", \"view\": \"envmap\", \"size\": \"96x64\", "
                            "\"environment\": {\"face_size\": 32}}";
    const std::string out = test::temp_path("env-out");
    const auto r = test::run_hdrcast_command("render " + scene + " --frames 3 --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    outs.push_back(test::read_file_text(out + "/000002.jpg"));
  }
  int w0 = 0, h0 = 0, w1 = 0, h1 = 0;
  const auto a = test::decode_jpeg_rgb(test::bytes_of(outs[0]), w0, h0);
  const auto b = test::decode_jpeg_rgb(test::bytes_of(outs[1]), w1, h1);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  int worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(int(a[i]) - int(b[i])));
  EXPECT_LE(worst, 1) << "largest difference of the shaded pictures";
}

TEST(FloatFrameSequences, AFolderThatMixesFormatsIsAnErrorNamingBoth) {
  const std::string dir = test::temp_path("mixed"), exr = test::temp_path("mixed-exr");
  write_twin_sequences(dir, exr, 2);
  fs::rename(exr + "/0001.exr", dir + "/0001.exr");
  fs::remove(dir + "/0001.hdr");
  const auto r = test::run_hdrcast_command("render " + dir + " --frames 2 --out " +
                                           test::temp_path("mixed-out"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("mixes RGBE frames (0000.hdr) and OpenEXR frames (0001.exr)"),
            std::string::npos)
      << r.err;
}

TEST(FloatFrameSequences, EightBitPicturesAreRefusedByName) {
  const std::string dir = test::temp_path("pngs");
  fs::create_directories(dir);
  std::ofstream(dir + "/0000.png") << "not looked at";
  for (const std::string& source : {dir, dir + "/0000.png", dir + "/%04d.png"}) {
    const auto r = test::run_hdrcast_command("render " + source + " --frames 1 --out " +
                                             test::temp_path("pngs-out"));
    EXPECT_EQ(r.code, 2) << source << ": " << r.err;
    EXPECT_NE(r.err.find("8-bit picture"), std::string::npos) << source << ": " << r.err;
  }
}

TEST(FloatFrameSequences, AnUnreadableExrFrameIsSkippedAndNamed) {
  const std::string rgbe = test::temp_path("bad-rgbe"), exr = test::temp_path("bad-exr");
  write_twin_sequences(rgbe, exr, 3);
  const std::string bad = exr + "/0001.exr";
  const std::string bytes = test::read_file_text(bad);
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 3);
  const std::string out = test::temp_path("bad-out");
  const auto r = test::run_hdrcast_command("render " + exr + " --no-loop --frames 3 --out " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(rendered_frames(out).size(), 2u) << "the two good frames, and not the bad one";
  EXPECT_NE(r.err.find("0001.exr"), std::string::npos) << r.err;
}

TEST(FloatFrameSequences, AFrameOfAnotherSizeIsSkippedAsSize) {
  const std::string rgbe = test::temp_path("size-rgbe"), exr = test::temp_path("size-exr");
  write_twin_sequences(rgbe, exr, 3);
  const std::string small = test::temp_path("size-small");
  ASSERT_TRUE(test::write_random_sequence(small, 32, 16, 1));
  const auto d =
      test::run_hdrcast_command("decode " + small + "/0000.hdr --out " + exr + "/0001.exr");
  ASSERT_EQ(d.code, 0) << d.err;
  const std::string out = test::temp_path("size-out");
  const auto r = test::run_hdrcast_command("render " + exr + " --no-loop --frames 3 --out " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(rendered_frames(out).size(), 2u) << "the two 64 x 32 frames, and not the 32 x 16 one";
  EXPECT_NE(r.err.find("0001.exr: 32 x 16, not the 64 x 32"), std::string::npos) << r.err;
}

TEST(FloatFrameSequences, InfoListsPartsLayersAndWhatAFrameReads) {
  const std::string corpus = std::string(HDRCAST_SOURCE_DIR) + "/tests/fuzz/corpus/exr/";
  const auto r = test::run_hdrcast_command("info " + corpus + "blender-layers.exr " + corpus +
                                           "data-window-dwaa.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  const auto& layers = j[0];
  EXPECT_EQ(layers["format"], "openexr");
  EXPECT_EQ(layers["layers"], nlohmann::json({"ViewLayer.Combined"}));
  EXPECT_EQ(layers["reads"]["layer"], "ViewLayer.Combined");
  EXPECT_EQ(
      layers["reads"]["channels"],
      nlohmann::json({"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B"}));
  EXPECT_EQ(layers["parts"][0]["channels"].size(), 4u);
  EXPECT_EQ(layers["parts"][0]["channels"][0]["type"], "half");
  EXPECT_EQ(layers["parts"][0]["compression"], "rle");
  const auto& window = j[1]["parts"][0];
  EXPECT_EQ(window["data_window"], nlohmann::json({2, 1, 8, 4}));
  EXPECT_EQ(window["display_window"], nlohmann::json({0, 0, 16, 8}));
  EXPECT_EQ(window["compression"], "dwaa");
}

}  // namespace
}  // namespace hdrcast
