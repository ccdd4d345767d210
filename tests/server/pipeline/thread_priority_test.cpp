// The pipeline's thread placement as the kernel sees it: with pinned threads the encoder on the
// map thread's core runs kBesideMapNice nice levels lower than the map thread, and every other
// stage at the map thread's level; unpinned, all at one level.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

// Each thread of this process named hdrcast-*, with its nice level (field 19 of its stat; the
// name, field 2, is read from comm, as it may hold spaces).
std::map<std::string, int> pipeline_thread_nice() {
  std::map<std::string, int> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm_file(task.path() / "comm"), stat_file(task.path() / "stat");
    std::string name, stat;
    if (!std::getline(comm_file, name) || !std::getline(stat_file, stat)) continue;
    if (name.rfind("hdrcast-", 0) != 0) continue;
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // from field 3 on
    std::string field;
    for (int i = 3; i <= 19 && fields >> field; ++i) {
      if (i == 19) out[name] = std::stoi(field);
    }
  }
  return out;
}

class ThreadPriority : public ::testing::TestWithParam<bool> {};

TEST_P(ThreadPriority, EncoderBesideTheMapThreadYieldsToIt) {
  const bool pinned = GetParam();
  if (pinned && std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one CPU: no pinning";
  const std::string dir = test::temp_path(pinned ? "priority-pinned" : "priority-unpinned");
  ASSERT_TRUE(test::write_random_sequence(dir, 64, 32, 2));
  Scene scene;
  scene.name = "priority";
  scene.frames = dir + "/%04d.hdr";
  scene.fps = 30;
  auto frames = resolve_frames(scene);
  ASSERT_TRUE(frames) << frames.error().message;
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  PipelineOptions o;
  o.realtime = false;  // runs until stopped, as fast as it can
  o.encode_always = true;
  o.encoders = 2;
  o.pin_threads = pinned;
  o.isa = best_kernel_isa();
  Pipeline pipeline(scene, *frames, o, hub, params);
  pipeline.start();
  // Wait (no fixed time) until all five stage threads are there and the encoder has set its
  // level: it does so first thing, but it may not have run yet.
  const int expected_gap = pinned ? kBesideMapNice : 0;
  std::map<std::string, int> nice;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    nice = pipeline_thread_nice();
    if (nice.size() == 5 && nice["hdrcast-encode2"] - nice["hdrcast-map"] == expected_gap) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pipeline.stop();
  ASSERT_EQ(nice.size(), 5u) << "expected decode, map, rows, encode and encode2";
  const int map_level = nice["hdrcast-map"];
  EXPECT_EQ(nice["hdrcast-encode2"], std::min(19, map_level + expected_gap));
  for (const char* same : {"hdrcast-decode", "hdrcast-rows", "hdrcast-encode"})
    EXPECT_EQ(nice[same], map_level) << same;
}

INSTANTIATE_TEST_SUITE_P(Placement, ThreadPriority, ::testing::Values(true, false),
                         [](const auto& param_info) {
                           return param_info.param ? "pinned" : "unpinned";
                         });

}  // namespace
}  // namespace hdrcast
