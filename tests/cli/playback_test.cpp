// `render` and `soak` end to end: the files docs/SPEC.md §5 describes with the values they
// claim, bad files mixed into a sequence (reported by reason, skipped, playback goes on), and
// an envmap scene through the shade stage.
#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gain_map/ultrahdr_file.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

int run_hdrcast(const std::string& args, std::string* out = nullptr) {
  const test::CommandRun r = test::run_hdrcast_command(args);
  if (out) *out = r.out;
  return r.code;
}

std::string generate(const std::string& name, const std::string& size, int frames) {
  const std::string out = test::temp_path("gen-" + name);
  EXPECT_EQ(run_hdrcast("generate " + name + " --out " + out + " --size " + size + " --frames " +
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
  ASSERT_EQ(run_hdrcast("render " + seq + " --out " + out + " --frames 15 --trace " + trace), 0);
  const auto rows = read_csv(trace);
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows[0].size(), 18u);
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

TEST(Render, HdrWritesUltraHdrFilesAroundTheSameSdrFrames) {
  const std::string seq = generate("tunnel-exit", "80x48", 4);
  const std::string sdr = test::temp_path("render-sdr"), hdr = test::temp_path("render-hdr");
  ASSERT_EQ(run_hdrcast("render " + seq + " --out " + sdr + " --frames 4"), 0);
  ASSERT_EQ(run_hdrcast("render " + seq + " --out " + hdr + " --frames 4 --hdr"), 0);
  double widest = 0;
  for (int i = 0; i < 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.jpg", i);
    const std::string plain = test::read_file_text(sdr + name);
    const std::string file = test::read_file_text(hdr + name);
    auto parts = split_ultrahdr(test::bytes_of(file));
    ASSERT_TRUE(parts.ok()) << name << ": " << parts.error().message;
    // The primary image shows the SDR frame, pixel for pixel.
    int w = 0, h = 0, sub = 0, pw = 0, ph = 0, psub = 0;
    const auto shown = test::decode_jpeg_rgb(parts->primary, w, h, &sub);
    const auto want = test::decode_jpeg_rgb(test::bytes_of(plain), pw, ph, &psub);
    ASSERT_FALSE(shown.empty()) << name;
    EXPECT_EQ(shown, want) << name;
    EXPECT_EQ(w, 80);
    const auto map = test::decode_jpeg_rgb(parts->gain_map, w, h, &sub);
    ASSERT_FALSE(map.empty()) << name;
    EXPECT_EQ(w, 20) << "a quarter of the width";
    EXPECT_EQ(h, 12);
    EXPECT_EQ(sub, TJSAMP_GRAY);
    EXPECT_TRUE(check_gain_map_metadata(parts->metadata).ok());
    widest = std::max(widest, parts->metadata.capacity_max_log2);
  }
  EXPECT_GT(widest, 3.0) << "the tunnel's exit is far above SDR white";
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
  ASSERT_EQ(run_hdrcast("soak " + seq + " --frames 40 --report " + report_path, &out), 0) << out;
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
  ASSERT_EQ(run_hdrcast("soak " + seq + " --frames 20000 --report " + report_path, &out), 0) << out;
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

// The stability measures in soak's report: windows of 11 frames, a strobe's flicker seen in the
// brightness change, and nothing of it with --no-measures.
TEST(Soak, ReportCarriesTheStabilityMeasures) {
  const std::string seq = generate("strobe", "64x36", 40);
  const std::string report_path = test::temp_path("soak-stability.json");
  std::string out;
  ASSERT_EQ(run_hdrcast("soak " + seq + " --frames 40 --report " + report_path, &out), 0) << out;
  const json r = json::parse(test::read_file_text(report_path));
  ASSERT_TRUE(r.contains("stability")) << r.dump(2);
  const json& ti = r["stability"]["temporal_incoherence"];
  EXPECT_EQ(ti["windows"], 30);
  for (const char* k : {"global", "global_worst_window", "local", "local_worst_window"})
    EXPECT_GE(ti[k].get<double>(), 0.0) << k;
  // The global measure is 1 - a correlation; the local one is weighted, so it may pass 1.
  EXPECT_LE(ti["global_worst_window"].get<double>(), 1.0);
  const json& b = r["stability"]["brightness_change_stops"];
  EXPECT_GT(b["p50"].get<double>(), 1.0) << "lit and unlit frames are several stops apart";
  EXPECT_GE(b["max"].get<double>(), b["p99"].get<double>());
  EXPECT_GT(b["explained_by_input"].get<double>(), 0.9) << "the input flickers as much";
  ASSERT_EQ(run_hdrcast("soak " + seq + " --frames 20 --no-measures --report " + report_path, &out),
            0);
  EXPECT_FALSE(json::parse(test::read_file_text(report_path)).contains("stability"));
}

TEST(Soak, CompareWritesATableAJsonFileAndAPlotPerVariant) {
  const std::string seq = generate("tunnel-exit", "64x36", 30);
  const std::string prefix = test::temp_path("compare");
  std::string out;
  ASSERT_EQ(
      run_hdrcast(
          "soak " + seq + " --compare none,exp,asym,asym:speed_up=6 --compare-out " + prefix, &out),
      0)
      << out;
  const std::string md = test::read_file_text(prefix + ".md");
  EXPECT_EQ(out, md) << "the table is printed as written";
  for (const char* v : {"| none |", "| exp |", "| asym:speed_up=6 |", "10 Hz dB"})
    EXPECT_NE(md.find(v), std::string::npos) << v << "\n" << md;
  const json j = json::parse(test::read_file_text(prefix + ".json"));
  ASSERT_EQ(j["variants"].size(), 4u);
  for (const json& v : j["variants"]) {
    EXPECT_EQ(v["frames"], 30);
    EXPECT_EQ(v["nonfinite_values"], 0);
    EXPECT_EQ(v["stability"]["temporal_incoherence"]["windows"], 20);
    EXPECT_EQ(v["frequency_response"].size(), 4u);
  }
  // A fixed exposure has no modulation (null), the others are damped more as the rate rises.
  EXPECT_TRUE(j["variants"][0]["frequency_response"][0]["gain_db"].is_null());
  const json& exp = j["variants"][1]["frequency_response"];
  EXPECT_LT(exp[3]["gain_db"].get<double>(), exp[0]["gain_db"].get<double>());
  // asym with speed_up=6 adapts faster into the light than asym's default 3 stops a second.
  EXPECT_GT(j["variants"][3]["adapted_max"].get<double>(),
            2 * j["variants"][2]["adapted_max"].get<double>());
  const std::string svg = test::read_file_text(prefix + ".svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("asym:speed_up=6: temporal incoherence"), std::string::npos);
  for (const char* bad : {"nan,", ",nan", "inf,", ",inf"})
    EXPECT_EQ(svg.find(bad), std::string::npos) << bad;
}

TEST(Soak, CompareRejectsAnUnknownModeOrField) {
  const std::string seq = generate("strobe", "32x18", 2);
  const std::string prefix = test::temp_path("compare-bad");
  EXPECT_EQ(run_hdrcast("soak " + seq + " --compare exp,sideways --compare-out " + prefix), 2);
  EXPECT_EQ(run_hdrcast("soak " + seq + " --compare exp:speed=3 --compare-out " + prefix), 2);
  EXPECT_EQ(run_hdrcast("soak " + seq + " --compare exp:speed_up=-1 --compare-out " + prefix), 2);
  EXPECT_EQ(run_hdrcast("soak " + seq + " --compare exp:speed_up --compare-out " + prefix), 2);
  EXPECT_FALSE(fs::exists(prefix + ".md"));
}

TEST(Render, TraceCarriesTheStabilityMeasures) {
  const std::string seq = generate("strobe", "64x36", 24);
  const std::string out_dir = test::temp_path("render-stability"),
                    trace = test::temp_path("render-stability.csv");
  std::string out;
  ASSERT_EQ(run_hdrcast("render " + seq + " --out " + out_dir + " --trace " + trace, &out), 0);
  const auto rows = read_csv(trace);
  ASSERT_EQ(rows.size(), 25u);
  ASSERT_EQ(rows[0].size(), 18u);
  EXPECT_EQ(rows[0][13], "out_log2_mean");
  EXPECT_EQ(rows[0][14], "incoherence");
  EXPECT_EQ(rows[0][15], "local_incoherence");
  EXPECT_EQ(rows[0][16], "in_log2_mean");
  EXPECT_EQ(rows[0][17], "key_incoherence");
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_LE(std::stod(rows[i][13]), 0.0) << "display luminance is at most 1";
    // The key is exact here: the input series is its log2, the key's own measure the same.
    EXPECT_NEAR(std::stod(rows[i][16]), std::log2(std::stod(rows[i][3])), 1e-5) << i;
    EXPECT_EQ(rows[i][17], rows[i][14]) << i;
    if (i < 11) {
      EXPECT_EQ(rows[i][14], "nan") << "no full window before frame 11";
    } else {
      EXPECT_GE(std::stod(rows[i][14]), 0.0) << i;
      EXPECT_GE(std::stod(rows[i][15]), 0.0) << i;
    }
  }
  const json r = json::parse(out);
  EXPECT_EQ(r["stability"]["temporal_incoherence"]["windows"], 14);
}

TEST(Render, EnvmapSceneRunsTheShadeStageOnAOneFrameEnvironment) {
  const std::string env = generate("orbit", "128x64", 1);
  const std::string scene = test::temp_path("envmap.json");
  std::ofstream(scene) << R"({"name": "t", "frames": ")" << env
                       << R"(/0000.hdr", "view": "envmap", "size": "64x48",
    "camera": {"degrees_per_second": 90}, "environment": {"face_size": 16, "mode": "exact"}})";
  const std::string out = test::temp_path("envmap-out"), trace = test::temp_path("envmap.csv");
  ASSERT_EQ(run_hdrcast("render " + scene + " --out " + out + " --frames 4 --trace " + trace), 0);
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
