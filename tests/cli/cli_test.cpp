// The hdrcast executable from outside: info and decode output, exit codes 0/1/2, one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "base/file_bytes.h"
#include "image_io/float_image_io.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"
#include "scene/frame_sequence.h"
#include "scene/scene.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using test::CommandRun;

CommandRun run(const std::string& args, const std::string& env = "") {
  return test::run_hdrcast_command(args, env);
}

std::string sample_file() {
  const std::string path = test::temp_path("cli-sample.hdr");
  RgbeWriteOptions o;
  o.exposure = 2.0;
  o.orientation = Orientation{true, false, false};  // +Y +X
  EXPECT_TRUE(write_rgbe_file(path, test::random_float_image(40, 30, 1), o).ok());
  return path;
}

TEST(Cli, InfoPrintsHeaderFactsAsJson) {
  const std::string path = sample_file();
  const CommandRun r = run("info " + path);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["file"], path);
  EXPECT_EQ(j[0]["width"], 40);
  EXPECT_EQ(j[0]["height"], 30);
  EXPECT_EQ(j[0]["orientation"], "+Y +X");
  EXPECT_EQ(j[0]["exposure"], 2.0);
  EXPECT_EQ(j[0]["format"], "32-bit_rle_rgbe");
  EXPECT_EQ(j[0]["scanlines"]["rle"], 30);
  EXPECT_EQ(j[0]["program"], "RADIANCE");
}

TEST(Cli, InfoCountsFlatScanlinesWhoseMarkersAreReadAsPixels) {
  RgbeImage img;
  img.resize(16, 4);
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    uint8_t* p = &img.bytes[4 * i];
    p[0] = p[1] = p[2] = i % 16 == 15 ? 1 : 5;  // each scanline ends in a (1, 1, 1, 128)
    p[3] = 128;
  }
  RgbeWriteOptions o;
  o.force_flat = true;
  o.escape_flat_markers = false;
  const std::string path = test::temp_path("cli-markers.hdr");
  ASSERT_TRUE(write_rgbe_file(path, img, o).ok());
  const CommandRun r = run("info " + path);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j[0]["scanlines"]["flat"], 4);
  EXPECT_EQ(j[0]["scanlines"]["old_rle"], 0);
  EXPECT_EQ(j[0]["scanlines"]["literal_markers"], 4);
}

TEST(Cli, InfoOnACorruptFileFailsWithOneLineNamingIt) {
  const std::string bad = test::data_dir() + "/regressions/stb317_run_past_end.hdr";
  const CommandRun r = run("info " + sample_file() + " " + bad);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(bad), std::string::npos);
  EXPECT_NE(r.err.find("scanline 0"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["width"], 40);  // the good file is still reported
  EXPECT_EQ(j[1]["error_code"], "corrupt");
}

TEST(Cli, DecodeWritesAFloatImageEqualToOurDecode) {
  const std::string path = sample_file();
  for (const char* ext : {".pfm", ".exr"}) {
    const std::string out = test::temp_path(std::string("cli-decoded") + ext);
    const CommandRun r = run("decode " + path + " --out " + out + " --convention rgbe");
    ASSERT_EQ(r.code, 0) << r.err;
    FloatImage written, ours;
    ASSERT_TRUE(read_float_image(out, written).ok());
    RgbeDecoder decoder(rgbe_kernels(KernelIsa::scalar));
    ASSERT_TRUE(decoder.decode_file(path, ours, {RgbeConvention::rgbe, false}).ok());
    EXPECT_EQ(written.rgb, ours.rgb) << ext;
  }
  const std::string raw = test::temp_path("cli-raw.pfm");
  ASSERT_EQ(run("decode " + path + " --out " + raw + " --raw").code, 0);
  FloatImage raw_img, cooked;
  ASSERT_TRUE(read_float_image(raw, raw_img).ok());
  RgbeDecoder decoder(rgbe_kernels(KernelIsa::scalar));
  ASSERT_TRUE(decoder.decode_file(path, cooked).ok());
  EXPECT_EQ(raw_img.rgb[0], cooked.rgb[0] * 2.0f);  // EXPOSURE=2 kept in the file values
}

TEST(Cli, BadUsageExitsWithTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("decode " + sample_file()).code, 2);  // --out missing
  EXPECT_EQ(run("decode x.hdr --out y.pfm --convention fancy").code, 2);
  const CommandRun k =
      run("decode " + sample_file() + " --out " + test::temp_path("k.pfm") + " --kernel mmx");
  EXPECT_EQ(k.code, 2);
  EXPECT_NE(k.err.find("mmx"), std::string::npos);
  const CommandRun env = run("info " + sample_file(), "HDRCAST_KERNEL=quantum");
  EXPECT_EQ(env.code, 2);
  EXPECT_NE(env.err.find("HDRCAST_KERNEL"), std::string::npos);
  EXPECT_EQ(run("bench nonsense").code, 2);
  EXPECT_EQ(run("--help").code, 0);
}

// A number option refuses NaN and the infinities as it refuses a value out of its range
// (CLI::Range alone lets NaN through): a pacing of NaN frames a second, or a cache of NaN MiB
// cast to a size, would be undefined.
TEST(Cli, NumberOptionsRefuseNanAndInfinity) {
  const std::string soak = "soak " + sample_file() + " --frames 1 ";
  for (const char* bad : {"nan", "inf", "-inf", "1e400", "0.05", "fast"}) {
    const CommandRun r = run(soak + "--fps " + bad);
    EXPECT_EQ(r.code, 2) << "--fps " << bad;
    EXPECT_NE(r.err.find("--fps"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run(soak + "--frame-cache-mb nan").code, 2);
  EXPECT_EQ(run(soak + "--seconds inf").code, 2);
  EXPECT_EQ(run("serve --frame-cache-total-mb nan").code, 2);
  EXPECT_EQ(run("serve --idle-stop -inf").code, 2);
  EXPECT_EQ(run(soak + "--fps 0.1 --no-measures").code, 0) << "the range's own end is in";
}

TEST(Cli, GenerateWritesFramesAndASceneThatLoads) {
  const std::string out = test::temp_path("gen");
  const CommandRun r =
      run("generate strobe extremes --out " + out + " --size 40x20 --frames 4 --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"strobe", "extremes"}) {
    const std::string dir = out + "/" + name;
    auto scene = load_scene(dir);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_EQ(scene->name, name);
    auto frames = resolve_frames(*scene);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    ASSERT_EQ(frames->size(), 4u);
    RgbeDecoder decoder(rgbe_kernels(KernelIsa::scalar));
    RgbeImage img;
    ScanlineCounts counts;
    ASSERT_TRUE(decoder.decode_file(frames->back().path, img, &counts).ok());
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(counts.rle, 20);  // RLE through our writer
  }
  // The same seed writes the same bytes.
  const std::string again = test::temp_path("gen-again");
  ASSERT_EQ(run("generate strobe --out " + again + " --size 40x20 --frames 4 --seed 3").code, 0);
  FrameBytes a, b;
  ASSERT_TRUE(read_file_bytes(out + "/strobe/0003.hdr", a, 1 << 20).ok());
  ASSERT_TRUE(read_file_bytes(again + "/strobe/0003.hdr", b, 1 << 20).ok());
  EXPECT_EQ(a, b);
  const CommandRun list = run("generate --list");
  EXPECT_EQ(list.code, 0);
  EXPECT_NE(list.out.find("tunnel-exit"), std::string::npos);
  EXPECT_EQ(run("generate nosuch --out " + out).code, 2);
  EXPECT_EQ(run("generate sky-day").code, 2);                           // no --out
  EXPECT_EQ(run("generate strobe --from x.exr --out " + out).code, 2);  // strobe takes no --from
  EXPECT_EQ(run("generate sweep --from /nonexistent.exr --out " + out).code, 1);
}

TEST(Cli, DecodeOfAMissingFileFailsWithOne) {
  const CommandRun r = run("decode /nonexistent/x.hdr --out " + test::temp_path("never.pfm"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/x.hdr"), std::string::npos);
}

}  // namespace
}  // namespace hdrcast

namespace hdrcast {
namespace {

// A sequence none of whose frames can be read: render and soak (plain, timed, compared) end
// with 1 and a line that says so, instead of going round for ever ("timeout" bounds the run:
// 124 would be its code).
TEST(Cli, RenderAndSoakOfASequenceWithNoReadableFrameExitWithOne) {
  const std::string dir = test::temp_path("all-garbage");
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 3; ++i)
    std::ofstream(dir + "/" + std::to_string(1000 + i).substr(1) + ".hdr")
        << std::string(3000, 'g');
  const std::string out = test::temp_path("all-garbage-out");
  for (const std::string& args :
       {"render " + dir + " --out " + out, "soak " + dir + " --frames 500",
        "soak " + dir + " --seconds 120", "soak " + dir + " --compare none,exp --frames 100"}) {
    const CommandRun r = run(args, "timeout 60");
    EXPECT_EQ(r.code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("no frame of all-garbage could be read"), std::string::npos)
        << args << "\n"
        << r.err;
  }
}

}  // namespace
}  // namespace hdrcast
