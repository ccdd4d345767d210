// `render` and `soak` end to end: the files docs/SPEC.md §5 describes with the values they
// claim, bad files mixed into a sequence (reported by reason, skipped, playback goes on), and
// an envmap scene through the shade stage.
#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

int run(const std::string& args, std::string* out = nullptr) {
  const std::string out_file = test::temp_path("run.out");
  const int status = std::system(
      (std::string(HDRCAST_EXE) + " " + args + " > " + out_file + " 2>/dev/null").c_str());
  if (out) {
    std::ifstream f(out_file);
    std::stringstream ss;
    ss << f.rdbuf();
    *out = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string generate(const std::string& name, const std::string& size, int frames) {
  const std::string out = test::temp_path("gen-" + name);
  EXPECT_EQ(run("generate " + name + " --out " + out + " --size " + size + " --frames " +
                std::to_string(frames)),
            0);
  return out + "/" + name;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

double jpeg_mean_luma(const std::string& path, int& w, int& h) {
  const std::string bytes = test::read_file_text(path);
  tjhandle tj = tjInitDecompress();
  int sub = 0, cs = 0;
  tjDecompressHeader3(tj, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), &w,
                      &h, &sub, &cs);
  std::vector<unsigned char> gray(size_t(w) * size_t(h));
  const int r = tjDecompress2(tj, reinterpret_cast<const unsigned char*>(bytes.data()),
                              bytes.size(), gray.data(), w, 0, h, TJPF_GRAY, 0);
  tjDestroy(tj);
  EXPECT_EQ(r, 0) << path;
  double sum = 0;
  for (unsigned char v : gray) sum += v;
  return sum / double(gray.size());
}

TEST(Render, WritesEveryFrameAndATraceWhoseOutMeanIsTheJpegs) {
  const std::string seq = generate("tunnel-exit", "80x48", 10);
  const std::string out = test::temp_path("render-out"), trace = test::temp_path("render.csv");
  ASSERT_EQ(run("render " + seq + " --out " + out + " --frames 15 --trace " + trace), 0);
  const auto rows = read_csv(trace);
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows[0].size(), 13u);
  EXPECT_EQ(rows[0][0], "frame");
  EXPECT_EQ(rows[0][12], "encode_ms");
  for (int i = 1; i <= 15; ++i) {
    const auto& r = rows[size_t(i)];
    EXPECT_EQ(std::stoi(r[0]), i - 1);
    EXPECT_EQ(std::stoi(r[2]), (i - 1) % 10) << "src_frame loops";
    EXPECT_NEAR(std::stod(r[1]), (i - 1) / 30.0, 1e-5) << "t";
    const double adapted = std::stod(r[5]), exposure = std::stod(r[6]);
    EXPECT_GT(adapted, 0);
    EXPECT_NEAR(exposure, 0.18 / adapted, 1e-6 * exposure) << "exposure = middle grey / adapted";
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.jpg", i - 1);
    int w = 0, h = 0;
    const double mean = jpeg_mean_luma(out + name, w, h);
    EXPECT_EQ(w, 80);
    EXPECT_EQ(h, 48);
    EXPECT_NEAR(mean, std::stod(r[7]), 1.5)
        << "out_mean is the output's mean luma, frame " << i - 1;
  }
  EXPECT_EQ(rows[1][11], "0.0000") << "no render stage in a direct-view scene";
}

TEST(Soak, BadFilesAreCountedByReasonAndPlaybackGoesOn) {
  const std::string seq = generate("sky-day", "64x32", 12);
  auto path = [&](int i) {
    char n[16];
    std::snprintf(n, sizeof n, "/%04d.hdr", i);
    return seq + n;
  };
  fs::resize_file(path(3), fs::file_size(path(3)) / 2);  // truncated
  std::ofstream(path(5), std::ios::trunc).close();       // zero bytes
  fs::remove(path(7));                                   // missing (a gap in the numbering)
  std::ofstream(path(9), std::ios::trunc)
      << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 32 +X 64\n\x02\x02\x7f\x7f garbage";
  const std::string report_path = test::temp_path("soak.json");
  std::string out;
  ASSERT_EQ(run("soak " + seq + " --frames 40 --report " + report_path, &out), 0) << out;
  std::ifstream f(report_path);
  const json r = json::parse(f);
  EXPECT_EQ(r["frames"], 40);
  EXPECT_EQ(r["nonfinite_values"], 0);
  EXPECT_GE(r["decode_errors"].get<int>(), 4);
  const json& reasons = r["decode_errors_by_reason"];
  EXPECT_TRUE(reasons.contains("missing")) << reasons.dump();
  EXPECT_TRUE(reasons.contains("empty")) << reasons.dump();
  EXPECT_TRUE(reasons.contains("truncated") || reasons.contains("corrupt")) << reasons.dump();
  for (const char* k :
       {"seconds", "fps", "dropped", "adapted_min", "adapted_max", "worst_out_mean_step",
        "stage_ms", "peak_rss_bytes", "rss_growth_second_half_bytes"})
    EXPECT_TRUE(r.contains(k)) << k;
  EXPECT_GT(r["adapted_min"].get<double>(), 0);
  EXPECT_LE(r["adapted_min"].get<double>(), r["adapted_max"].get<double>());
  EXPECT_TRUE(r["stage_ms"].contains("tonemap"));
}

// A long run on the extreme frames (black, 1e-30, the largest value, a lone hot pixel,
// subnormals, alternation): nothing nonfinite, adaptation bounded, flat memory, no leaked
// threads or descriptors. (The million-frame run is in the closing notes; this one fits CI.)
TEST(Soak, LongRunOnExtremeFramesStaysFiniteFlatAndBounded) {
  const std::string seq = generate("extremes", "64x32", 16);
  const std::string report_path = test::temp_path("soak-long.json");
  std::string out;
  ASSERT_EQ(run("soak " + seq + " --frames 20000 --report " + report_path, &out), 0) << out;
  const json r = json::parse(test::read_file_text(report_path));
  EXPECT_EQ(r["frames"], 20000);
  EXPECT_EQ(r["nonfinite_values"], 0);
  EXPECT_EQ(r["decode_errors"], 0);
  EXPECT_GT(r["adapted_min"].get<double>(), 0);
  EXPECT_LT(r["adapted_max"].get<double>(), 1e39);
  // Under a sanitizer (time_scale > 1) freed memory sits in a quarantine, so RSS grows with
  // any allocation; the flat-memory check means something only in a plain build.
  if (test::time_scale() == 1.0) {
    EXPECT_LT(std::abs(r["rss_growth_second_half_bytes"].get<int64_t>()), 1 << 20) << r.dump(2);
  }
  EXPECT_EQ(r["threads_after"], r["threads_before"]);
  EXPECT_EQ(r["fds_after"], r["fds_before"]);
}

TEST(Render, EnvmapSceneRunsTheShadeStageOnAOneFrameEnvironment) {
  const std::string env = generate("orbit", "128x64", 1);
  const std::string scene = test::temp_path("envmap.json");
  std::ofstream(scene) << R"({"name": "t", "frames": ")" << env
                       << R"(/0000.hdr", "view": "envmap", "size": "64x48",
    "camera": {"degrees_per_second": 90}, "environment": {"face_size": 16, "mode": "exact"}})";
  const std::string out = test::temp_path("envmap-out"), trace = test::temp_path("envmap.csv");
  ASSERT_EQ(run("render " + scene + " --out " + out + " --frames 4 --trace " + trace), 0);
  const auto rows = read_csv(trace);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_GT(std::stod(rows[1][11]), 0) << "render_ms";
  EXPECT_GT(std::stod(rows[1][4]), 0) << "key of the environment";
  EXPECT_EQ(std::stod(rows[2][4 + 4]), 0) << "decoded once: later frames have no decode time";
  int w = 0, h = 0;
  jpeg_mean_luma(out + "/000003.jpg", w, h);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
}

}  // namespace
}  // namespace hdrcast
