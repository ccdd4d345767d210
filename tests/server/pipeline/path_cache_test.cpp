// The measured path choices kept on disk: what is stored is what is read back, a broken or
// foreign file is measured over, the oldest entries go, and the kernel rule follows its figures.
#include "pipeline/path_cache.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace hdrcast {
namespace {

PathChoice sample_choice(double scale = 1.0) {
  PathChoice c;
  c.tone = TonePath::rgbx_turbojpeg;
  c.rgbe_frames = false;
  c.fused_ms = 5.25 * scale;
  c.rgbx_ms = 3.125 * scale;
  c.turbojpeg_ms = 1.0 / 3.0;
  c.rgbe_frame_ms = 7.5 * scale;
  c.float_frame_ms = 6.0 * scale;
  c.why = "the figures";
  return c;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = test::temp_path(name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(PathCache, WhatIsStoredIsReadBackExactly) {
  const std::string dir = fresh_dir("path-cache-round-trip") + "/nested/folder";
  EXPECT_FALSE(load_cached_paths(dir, "k"));  // no folder yet
  const PathChoice c = sample_choice();
  ASSERT_TRUE(store_cached_paths(dir, "k", c));
  const auto back = load_cached_paths(dir, "k");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->tone, c.tone);
  EXPECT_EQ(back->rgbe_frames, c.rgbe_frames);
  EXPECT_EQ(back->fused_ms, c.fused_ms);
  EXPECT_EQ(back->rgbx_ms, c.rgbx_ms);
  EXPECT_EQ(back->turbojpeg_ms, c.turbojpeg_ms);  // doubles round-trip bit for bit
  EXPECT_EQ(back->rgbe_frame_ms, c.rgbe_frame_ms);
  EXPECT_EQ(back->float_frame_ms, c.float_frame_ms);
  EXPECT_EQ(back->why.rfind("the figures (measured ", 0), 0u) << back->why;
  EXPECT_NE(back->why.find("cached"), std::string::npos) << back->why;
  EXPECT_FALSE(load_cached_paths(dir, "another machine"));
  // Replacing the entry keeps one.
  ASSERT_TRUE(store_cached_paths(dir, "k", sample_choice(2.0)));
  EXPECT_EQ(load_cached_paths(dir, "k")->fused_ms, 10.5);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "paths.json");  // no temporary left behind
}

TEST(PathCache, ABrokenFileIsMeasuredOverNotTrusted) {
  const std::string dir = fresh_dir("path-cache-broken");
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/paths.json";
  const auto write = [&](const std::string& text) { std::ofstream(file) << text; };
  write("{\"format\": 1, \"machines\": {\"k\": {\"tone_path\": \"fused-yu");  // cut short
  EXPECT_FALSE(load_cached_paths(dir, "k"));
  write(nlohmann::json{{"format", 1}, {"machines", {{"k", nlohmann::json::object()}}}}.dump());
  EXPECT_FALSE(load_cached_paths(dir, "k"));                      // an empty entry
  ASSERT_TRUE(store_cached_paths(dir, "good", sample_choice()));  // over the broken file
  EXPECT_TRUE(load_cached_paths(dir, "good"));
  // Entries that lack a field, carry a wrong type or value, or a file of another format.
  const auto entry = [] {
    nlohmann::json e = {{"tone_path", "fused-yuv"}, {"rgbe_frames", true}, {"fused_ms", 1.0},
                        {"rgbx_ms", 1.0},           {"turbojpeg_ms", 1.0}, {"rgbe_frame_ms", 1.0},
                        {"float_frame_ms", 1.0},    {"why", "w"},          {"measured", "t"}};
    return e;
  };
  const auto with = [&](const nlohmann::json& e, int format = 1) {
    write(nlohmann::json{{"format", format}, {"machines", {{"k", e}}}}.dump());
    return load_cached_paths(dir, "k");
  };
  EXPECT_TRUE(with(entry()));
  EXPECT_FALSE(with(entry(), 2));
  for (const char* field : {"tone_path", "rgbe_frames", "fused_ms", "float_frame_ms", "why"}) {
    nlohmann::json e = entry();
    e.erase(field);
    EXPECT_FALSE(with(e)) << field;
  }
  nlohmann::json e = entry();
  e["tone_path"] = "measured";
  EXPECT_FALSE(with(e));
  e = entry();
  e["fused_ms"] = -1.0;
  EXPECT_FALSE(with(e));
  e = entry();
  e["rgbe_frames"] = "yes";
  EXPECT_FALSE(with(e));
  write("[1, 2, 3]");
  EXPECT_FALSE(load_cached_paths(dir, "k"));
}

TEST(PathCache, KeepsTheNewestEntriesOnly) {
  const std::string dir = fresh_dir("path-cache-many");
  const int n = kMaxCachedMachines + 3;
  for (int i = 0; i < n; ++i) ASSERT_TRUE(store_cached_paths(dir, fmt::format("m{}", i), {}));
  std::ifstream in(dir + "/paths.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(int(j["machines"].size()), kMaxCachedMachines);
  EXPECT_TRUE(j["machines"].contains(fmt::format("m{}", n - 1)));  // the last one stays
}

TEST(PathCache, TheKeyNamesTheMachineTheKernelsAndTheBuild) {
  const std::string a = machine_class_key(KernelIsa::avx2), s = machine_class_key(KernelIsa::sse2);
  EXPECT_NE(a, s);
  EXPECT_NE(a.find("| avx2 |"), std::string::npos) << a;
  EXPECT_NE(a.find(cpu_description()), std::string::npos) << a;
  EXPECT_EQ(a.find("build unknown"), std::string::npos) << a;  // the test binary has a build ID
  EXPECT_EQ(a, machine_class_key(KernelIsa::avx2));
}

TEST(PathCache, TheFolderFollowsTheEnvironment) {
  const char* saved = std::getenv("HDRCAST_CACHE_DIR");
  const std::string keep = saved ? saved : "";
  setenv("HDRCAST_CACHE_DIR", "/somewhere/else", 1);
  EXPECT_EQ(path_cache_dir(), "/somewhere/else");
  setenv("HDRCAST_CACHE_DIR", "", 1);
  EXPECT_FALSE(path_cache_dir());  // set and empty: no cache
  unsetenv("HDRCAST_CACHE_DIR");
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const std::string keep_xdg = xdg ? xdg : "";
  setenv("XDG_CACHE_HOME", "/x/cache", 1);
  EXPECT_EQ(path_cache_dir(), "/x/cache/hdrcast");
  if (xdg)
    setenv("XDG_CACHE_HOME", keep_xdg.c_str(), 1);
  else
    unsetenv("XDG_CACHE_HOME");
  if (saved) setenv("HDRCAST_CACHE_DIR", keep.c_str(), 1);
}

TEST(KernelChoice, AvxTwoOnlyWhenMeasurablyFaster) {
  PathChoice wide = sample_choice(), narrow = sample_choice();
  wide.rgbe_frames = narrow.rgbe_frames = true;
  wide.rgbe_frame_ms = 4.0;
  narrow.rgbe_frame_ms = 7.0;
  KernelChoice k = choose_kernel(KernelIsa::avx512, &wide, &narrow);
  EXPECT_EQ(k.isa, KernelIsa::avx512);
  EXPECT_NE(k.why.find("4.00 ms"), std::string::npos) << k.why;
  EXPECT_NE(k.why.find("7.00 ms"), std::string::npos) << k.why;
  narrow.rgbe_frame_ms = 3.95;  // 1 % faster: within the margin
  EXPECT_EQ(choose_kernel(KernelIsa::avx512, &wide, &narrow).isa, KernelIsa::avx512);
  narrow.rgbe_frame_ms = 3.8;  // 5 % faster
  EXPECT_EQ(choose_kernel(KernelIsa::avx512, &wide, &narrow).isa, KernelIsa::avx2);
  // Each side is timed by the frame form its own measurement chose.
  narrow.rgbe_frames = false;
  narrow.float_frame_ms = 4.5;
  EXPECT_EQ(choose_kernel(KernelIsa::avx512, &wide, &narrow).isa, KernelIsa::avx512);
  // Without AVX-512 there is nothing to choose between.
  k = choose_kernel(KernelIsa::avx2, nullptr, nullptr);
  EXPECT_EQ(k.isa, KernelIsa::avx2);
  EXPECT_NE(k.why.find("widest"), std::string::npos) << k.why;
  EXPECT_EQ(choose_kernel(KernelIsa::sse2, nullptr, nullptr).isa, KernelIsa::sse2);
}

TEST(KernelChoice, TheMeasuredChoiceIsOneThisCpuRuns) {
  const KernelChoice& k = measured_kernel_isa();
  EXPECT_TRUE(cpu_supports(k.isa));
  EXPECT_TRUE(k.isa == best_kernel_isa() || k.isa == KernelIsa::avx2);
  EXPECT_NE(k.why.find(to_string(k.isa)), std::string::npos) << k.why;
  EXPECT_EQ(&k, &measured_kernel_isa());
}

}  // namespace
}  // namespace hdrcast
