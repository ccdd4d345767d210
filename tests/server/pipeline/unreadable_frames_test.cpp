// Frames the pipeline cannot take: a source none of whose frames decodes ends a run that asks
// for it and backs off in one that does not; a frame of another size than the sequence's, or
// over the pixel limit, is skipped with its own reason; a followed frame that failed is read
// again once its file changes.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "image_io/float_image_io.h"
#include "pipeline/frame_hub.h"
#include "pipeline/frame_list.h"
#include "pipeline/pipeline.h"
#include "rgbe/writer.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

void write_garbage(const fs::path& path) {
  std::ofstream(path, std::ios::binary) << std::string(4000, '\x5a');
}

void write_frame(const fs::path& path, int w, int h, uint32_t seed) {
  ASSERT_TRUE(write_rgbe_file(path.string(), test::random_float_image(w, h, seed, -4, 4)));
}

Scene folder_scene(const fs::path& dir) {
  Scene s;
  s.name = dir.filename().string();
  s.frames = (dir / "%04d.hdr").string();
  s.fps = 30;
  return s;
}

PipelineOptions run_options() {
  PipelineOptions o;
  o.realtime = false;
  o.encode_always = true;
  o.pin_threads = false;
  o.isa = best_kernel_isa();
  return o;
}

// Plays the scene's frames once, unpaced, up to max_frames, and returns what the run saw.
PipelineSnapshot play_once(const Scene& scene, PipelineOptions o) {
  auto frames = resolve_frames(scene);
  EXPECT_TRUE(frames) << frames.error().message;
  if (!frames) return {};
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  Pipeline p(scene, *frames, o, hub, params);
  p.start();
  EXPECT_TRUE(p.wait_for(20s)) << "the run did not end";
  p.stop();
  return p.snapshot();
}

// A paced (served) pipeline over the scene's frames, started; stopped when it goes.
struct PacedRun {
  explicit PacedRun(const Scene& scene) : params(LiveParams::from_scene(scene)) {
    auto frames = resolve_frames(scene);
    EXPECT_TRUE(frames);
    PipelineOptions o = run_options();
    o.realtime = true;
    pipeline = std::make_unique<Pipeline>(scene, frames ? *frames : std::vector<FrameRef>{}, o, hub,
                                          params);
    pipeline->start();
  }
  FrameHub hub;
  LiveParamsStore params;
  std::unique_ptr<Pipeline> pipeline;
};

int64_t failed_count(const PipelineSnapshot& s) {
  int64_t n = 0;
  for (const auto& [reason, count] : s.failed) n += count;
  return n;
}

TEST(UnreadableFrames, ARunThatAsksEndsWhenNoFrameOfAPassDecodes) {
  const fs::path dir = test::temp_path("unreadable-run");
  fs::create_directories(dir);
  for (int i = 0; i < 3; ++i) write_garbage(dir / fmt::format("{:04d}.hdr", i));
  Scene scene = folder_scene(dir);
  scene.loop = true;  // would go round for ever
  PipelineOptions o = run_options();
  o.end_when_unreadable = true;
  o.max_frames = 1000;
  const PipelineSnapshot s = play_once(scene, o);
  EXPECT_TRUE(s.unreadable);
  EXPECT_EQ(s.frames_out, 0);
  EXPECT_EQ(failed_count(s), 3) << "one pass, then the end";
  ASSERT_TRUE(s.last_failure);
  EXPECT_EQ(s.last_failure->reason, "format");
  EXPECT_EQ(fs::path(s.last_failure->file).filename(), "0002.hdr");
  EXPECT_GT(s.last_failure->unix_time, 1.7e9);
  EXPECT_NE(no_frame_read_message(s).find("no frame of unreadable-run"), std::string::npos)
      << no_frame_read_message(s);
}

// Served (paced, no end): a pass that decodes nothing waits 0.5 s, then 1 s, 2 s ..., so an
// unreadable channel costs a few reads, not a core; a frame that becomes readable is shown.
TEST(UnreadableFrames, AServedSourceBacksOffAndRecoversWhenAFrameIsFixed) {
  const fs::path dir = test::temp_path("unreadable-served");
  fs::create_directories(dir);
  for (int i = 0; i < 3; ++i) write_garbage(dir / fmt::format("{:04d}.hdr", i));
  const Scene scene = folder_scene(dir);
  PacedRun run(scene);
  Pipeline& p = *run.pipeline;
  FrameHub& hub = run.hub;
  const auto t0 = Clock::now();
  ASSERT_TRUE(test::wait_for([&] { return p.snapshot().unreadable; }));
  std::this_thread::sleep_for(2s);
  const double seconds = test::seconds_since(t0);
  // Passes at about 0, 0.5, 1.5 (and 3.5) s: without the backoff, thousands of reads.
  const int64_t tried = failed_count(p.snapshot());
  EXPECT_GE(tried, 3);
  EXPECT_LE(tried, 3 * (2 + int64_t(std::log2(1 + seconds / 0.5)) + 1)) << seconds << " s";
  write_frame(dir / "0001.hdr", 32, 16, 7);
  EXPECT_TRUE(test::wait_for([&] { return hub.latest() != nullptr; }, 40))
      << "the fixed frame was never shown";
  EXPECT_FALSE(p.snapshot().unreadable);
  p.stop();
}

TEST(UnreadableFrames, AFrameOfAnotherSizeIsSkippedAsSizeUnlessTheSceneMixesSizes) {
  const fs::path dir = test::temp_path("other-size");
  fs::create_directories(dir);
  for (int i = 0; i < 4; ++i)
    write_frame(dir / fmt::format("{:04d}.hdr", i), i == 2 ? 64 : 32, i == 2 ? 64 : 16, i);
  for (bool mixed : {false, true}) {
    Scene scene = folder_scene(dir);
    scene.loop = false;
    scene.mixed_sizes = mixed;
    PipelineOptions o = run_options();
    o.max_frames = 4;
    const PipelineSnapshot s = play_once(scene, o);
    EXPECT_EQ(s.frames_out, mixed ? 4 : 3) << "mixed " << mixed;
    EXPECT_EQ(s.failed.count("size") ? s.failed.at("size") : 0, mixed ? 0 : 1);
  }
}

TEST(UnreadableFrames, AFrameOverThePixelLimitIsSkippedBeforeItIsRead) {
  const fs::path dir = test::temp_path("over-limit");
  fs::create_directories(dir);
  for (int i = 0; i < 3; ++i)
    write_frame(dir / fmt::format("{:04d}.hdr", i), i == 1 ? 256 : 32, i == 1 ? 256 : 16, i);
  Scene scene = folder_scene(dir);
  scene.loop = false;
  scene.mixed_sizes = true;
  PipelineOptions o = run_options();
  o.max_frames = 3;
  o.max_frame_pixels = 64 * 64;
  const PipelineSnapshot s = play_once(scene, o);
  EXPECT_EQ(s.frames_out, 2);
  ASSERT_EQ(s.failed.count("limit"), 1u);
  EXPECT_EQ(s.failed.at("limit"), 1);
}

TEST(UnreadableFrames, AFailedFrameIsTakenAgainOnlyOnceItsFileChanges) {
  const fs::path dir = test::temp_path("changed-after-failure");
  fs::create_directories(dir);
  write_frame(dir / "0000.hdr", 32, 16, 1);
  write_garbage(dir / "0001.hdr");
  Scene scene = folder_scene(dir);
  scene.follow = true;
  auto frames = resolve_frames(scene);
  ASSERT_TRUE(frames);
  FrameList list(scene, *frames);
  EXPECT_FALSE(list.changed("0001.hdr")) << "it never failed";
  const std::string path = (dir / "0001.hdr").string();
  EXPECT_FALSE(list.note_failed(1, FrameList::stamp_of(path)));
  EXPECT_FALSE(list.changed("0001.hdr")) << "the same file as when it failed";
  std::ofstream(dir / "0001.hdr", std::ios::binary | std::ios::app) << "more";
  const auto again = list.changed("0001.hdr");
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, 1u);
  EXPECT_FALSE(list.changed("0001.hdr")) << "taken again once";
  EXPECT_FALSE(list.changed("0000.hdr"));
  // Written while it was read: to be read again at once.
  const FrameList::FileStamp before = FrameList::stamp_of(path);
  std::ofstream(path, std::ios::binary | std::ios::app) << "even more";
  EXPECT_TRUE(list.note_failed(1, before));
}

// The writer's two closes: half a frame, closed (read, truncated), the rest appended and
// closed again: the frame is read again and shown.
TEST(UnreadableFrames, AFollowedFrameWrittenInTwoClosesIsShown) {
  const fs::path dir = test::temp_path("two-closes");
  fs::create_directories(dir);
  write_frame(dir / "0000.hdr", 32, 16, 1);
  write_frame(dir / "whole.tmp", 32, 16, 2);
  const std::string whole = test::read_file_text((dir / "whole.tmp").string());
  fs::remove(dir / "whole.tmp");
  Scene scene = folder_scene(dir);
  scene.follow = true;
  PacedRun run(scene);
  Pipeline& p = *run.pipeline;
  ASSERT_TRUE(test::wait_for([&] { return p.snapshot().frames_in >= 1; }));
  std::ofstream(dir / "0001.hdr", std::ios::binary) << whole.substr(0, whole.size() / 2);
  ASSERT_TRUE(test::wait_for([&] { return failed_count(p.snapshot()) >= 1; }))
      << "the half frame was not read";
  std::ofstream(dir / "0001.hdr", std::ios::binary | std::ios::app)
      << whole.substr(whole.size() / 2);
  EXPECT_TRUE(test::wait_for([&] { return p.snapshot().src_frame == 1; }))
      << "the completed frame was never shown: " << p.snapshot().frames_in << " decoded, "
      << failed_count(p.snapshot()) << " failed, " << p.snapshot().dropped << " dropped, "
      << p.snapshot().frames_out << " out, of " << p.snapshot().source_frames;
  p.stop();
}

// A renderer writing OpenEXR frames into a followed folder: one renamed into place, one written
// in place in two halves (read, failed, read again once whole), in a folder that began empty.
TEST(UnreadableFrames, AFollowedFolderOfExrFramesPlaysThemAsTheyCome) {
  const fs::path dir = test::temp_path("followed-exr");
  fs::create_directories(dir);
  Scene scene;
  scene.name = "followed-exr";
  scene.frames = dir.string();
  scene.fps = 30;
  scene.follow = true;
  PacedRun run(scene);
  Pipeline& p = *run.pipeline;
  // Written beside the folder (on the same file system), then renamed into it.
  const std::string first = test::temp_path("followed-exr-0000.exr");
  ASSERT_TRUE(write_float_image(first, test::random_float_image(32, 16, 5, -4, 4)));
  fs::rename(first, dir / "0000.exr");
  ASSERT_TRUE(test::wait_for([&] { return p.snapshot().frames_in >= 1; }))
      << "the renamed EXR frame was never decoded";
  EXPECT_EQ(p.snapshot().frame_format, "OpenEXR");
  EXPECT_EQ(p.snapshot().frame_form, "float");
  const std::string aside = test::temp_path("followed-exr-whole.exr");
  ASSERT_TRUE(write_float_image(aside, test::random_float_image(32, 16, 6, -4, 4)));
  const std::string whole = test::read_file_text(aside);
  std::ofstream(dir / "0001.exr", std::ios::binary) << whole.substr(0, whole.size() / 2);
  ASSERT_TRUE(test::wait_for([&] { return failed_count(p.snapshot()) >= 1; }))
      << "the half EXR frame was not read";
  std::ofstream(dir / "0001.exr", std::ios::binary | std::ios::app)
      << whole.substr(whole.size() / 2);
  EXPECT_TRUE(test::wait_for([&] { return p.snapshot().src_frame == 1; }))
      << "the completed EXR frame was never shown: " << p.snapshot().frames_in << " decoded, "
      << failed_count(p.snapshot()) << " failed, of " << p.snapshot().source_frames;
  p.stop();
}

}  // namespace
}  // namespace hdrcast
