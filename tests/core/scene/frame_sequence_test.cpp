// Frame listing: patterns with gaps, folders in name order, single files, and refusals.
#include "scene/frame_sequence.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

Scene scene_for(const std::string& frames, const std::string& base) {
  Scene s;
  s.source = "scene.json";
  s.frames = frames;
  s.base_dir = base;
  return s;
}

TEST(FrameSequence, PatternListsEveryNumberBetweenTheFirstAndLastWithGaps) {
  const fs::path dir = test::temp_path("frames-pattern");
  fs::create_directories(dir);
  for (const char* n : {"0003.hdr", "0004.hdr", "0006.hdr", "04.hdr", "0005.txt", "x0007.hdr"})
    std::ofstream(dir / n) << "x";
  auto frames = resolve_frames(scene_for("%04d.hdr", dir.string()));
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  ASSERT_EQ(frames->size(), 4u);  // 3, 4, 5 (missing), 6
  EXPECT_EQ((*frames)[0].number, 3);
  EXPECT_EQ((*frames)[2].number, 5);
  EXPECT_FALSE(fs::exists((*frames)[2].path));
  EXPECT_EQ(fs::path((*frames)[3].path).filename(), "0006.hdr");
}

TEST(FrameSequence, FolderIsReadInNameOrderAndAFileIsOneFrame) {
  const fs::path dir = test::temp_path("frames-folder");
  fs::create_directories(dir);
  for (const char* n : {"b.hdr", "a.hdr", "c.txt"}) std::ofstream(dir / n) << "x";
  auto frames = resolve_frames(scene_for(dir.string(), ""));
  ASSERT_TRUE(frames.ok());
  ASSERT_EQ(frames->size(), 2u);
  EXPECT_EQ(fs::path((*frames)[0].path).filename(), "a.hdr");
  auto one = resolve_frames(scene_for("b.hdr", dir.string()));
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->size(), 1u);
}

TEST(FrameSequence, RefusesBadPatternsAndEmptySources) {
  const fs::path dir = test::temp_path("frames-bad");
  fs::create_directories(dir);
  EXPECT_EQ(resolve_frames(scene_for("%04d.hdr", dir.string())).error().code, ErrorCode::io);
  EXPECT_EQ(resolve_frames(scene_for("%s.hdr", dir.string())).error().code, ErrorCode::usage);
  EXPECT_EQ(resolve_frames(scene_for("%d_%d.hdr", dir.string())).error().code, ErrorCode::usage);
  EXPECT_EQ(resolve_frames(scene_for("missing.hdr", dir.string())).error().code, ErrorCode::io);
  EXPECT_EQ(resolve_frames(scene_for(dir.string(), "")).error().code, ErrorCode::io);
  std::ofstream(dir / "1.hdr") << "x";
  std::ofstream(dir / "2.hdr") << "x";
  EXPECT_EQ(resolve_frames(scene_for("%d.hdr", dir.string()), 1).error().code, ErrorCode::limit);
}

// A far number is a jump in the numbering: one entry for it, not one per number between.
TEST(FrameSequence, AFarNumberIsOneEntryAndShortGapsAreListedAsMissing) {
  const fs::path dir = test::temp_path("frames-sparse");
  fs::create_directories(dir);
  for (const char* n : {"0001.hdr", "0003.hdr", "9999999.hdr"}) std::ofstream(dir / n) << "x";
  auto frames = resolve_frames(scene_for("%04d.hdr", dir.string()));
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  ASSERT_EQ(frames->size(), 4u);  // 1, 2 (missing), 3, 9999999
  EXPECT_EQ((*frames)[1].number, 2);
  EXPECT_EQ((*frames)[3].number, 9999999);
  EXPECT_EQ(fs::path((*frames)[3].path).filename(), "9999999.hdr");
  // A gap of exactly kLongestListedGap numbers is still listed; one more is a jump.
  Scene scene = scene_for("%04d.hdr", dir.string());
  std::vector<FrameRef> grown = {{0, (dir / "0000.hdr").string()}};
  const int listed = kLongestListedGap + 1, jumped = listed + kLongestListedGap + 2;
  char name[32];
  std::snprintf(name, sizeof name, "%04d.hdr", listed);
  ASSERT_TRUE(add_frame_file(scene, name, grown));
  EXPECT_EQ(grown.size(), size_t(listed) + 1);
  std::snprintf(name, sizeof name, "%04d.hdr", jumped);
  ASSERT_TRUE(add_frame_file(scene, name, grown));
  EXPECT_EQ(grown.size(), size_t(listed) + 2);
  EXPECT_EQ(grown.back().number, jumped);
}

TEST(FrameSequence, AFollowedFolderTakesAFarNumberAndThenTheOnesBeforeItInOrder) {
  const fs::path dir = test::temp_path("frames-follow-sparse");
  fs::create_directories(dir);
  Scene scene = scene_for("%04d.hdr", dir.string());
  std::vector<FrameRef> frames;
  for (const char* n : {"0000.hdr", "0001.hdr", "9999999.hdr", "0002.hdr", "0003.hdr"})
    ASSERT_TRUE(add_frame_file(scene, n, frames)) << n;
  ASSERT_EQ(frames.size(), 5u);
  for (size_t i = 0; i + 1 < frames.size(); ++i) EXPECT_LT(frames[i].number, frames[i + 1].number);
  EXPECT_EQ(frames.back().number, 9999999);
  EXPECT_FALSE(add_frame_file(scene, "0002.hdr", frames)) << "listed already";
  EXPECT_FALSE(add_frame_file(scene, "0004.hdr", frames, frames.size())) << "past max_frames";
}

}  // namespace
}  // namespace hdrcast
