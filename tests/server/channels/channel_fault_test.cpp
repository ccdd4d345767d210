// A channel that cannot show its frames is its own failure: its poster fails within a bounded
// time and is not tried again before a backoff, its fault (what, file, when) is reported, and
// meanwhile every other channel starts, stops and makes its poster (the ThreadSanitizer suite
// runs this).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "channels/channel_manager.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// A library of one good sequence and one file that is no picture (one frame: the case that
// used to retry for ever while holding the thumbnail lock).
std::vector<LibraryScene> good_and_bad() {
  const std::string root = test::temp_path("faults");
  EXPECT_TRUE(test::write_random_sequence(root + "/good", 32, 16, 4));
  fs::create_directories(root + "/bad");
  std::ofstream(root + "/bad/0000.hdr", std::ios::binary) << std::string(4000, '\x13');
  auto library = load_scene_library({root + "/good", root + "/bad/0000.hdr"});
  EXPECT_TRUE(library.ok()) << library.error().message;
  return library.ok() ? std::move(library->scenes) : std::vector<LibraryScene>{};
}

ChannelManagerOptions fast_idle() {
  ChannelManagerOptions o;
  o.idle_stop = 200ms;
  o.isa = best_kernel_isa();
  return o;
}

TEST(Channels, AnUnreadableChannelsPosterFailsInTimeAndWaitsOutABackoff) {
  ChannelManager m(good_and_bad(), fast_idle());
  ASSERT_EQ(m.channels().size(), 2u);
  Channel& bad = *m.channels()[1];
  auto t0 = Clock::now();
  auto poster = bad.thumbnail();
  ASSERT_FALSE(poster.ok());
  EXPECT_LT(test::seconds_since(t0), 10.0) << "the poster's failure took too long";
  EXPECT_NE(poster.error().message.find("no frame of"), std::string::npos)
      << poster.error().message;
  const auto fault = bad.fault();
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->what, "poster");
  EXPECT_EQ(fs::path(fault->file).filename(), "0000.hdr");
  EXPECT_GT(fault->unix_time, 1.7e9);
  // Within the backoff the answer is the same error, at once, with no pipeline run.
  t0 = Clock::now();
  auto again = bad.thumbnail();
  EXPECT_FALSE(again.ok());
  EXPECT_LT(test::seconds_since(t0), 0.5);
  EXPECT_EQ(again.error().message, poster.error().message);
  // The good one has a poster and no fault.
  Channel& good = *m.channels()[0];
  EXPECT_TRUE(good.thumbnail().ok());
  EXPECT_FALSE(good.fault());
}

TEST(Channels, AnUnreadableRunningChannelSaysSoAndStopsPromptly) {
  ChannelManager m(good_and_bad(), fast_idle());
  Channel& bad = *m.channels()[1];
  ASSERT_TRUE(m.use(bad).ok());
  const auto t0 = Clock::now();
  while (!(bad.fault() && bad.fault()->what == "frames") && test::seconds_since(t0) < 20)
    std::this_thread::sleep_for(10ms);
  const auto fault = bad.fault();
  ASSERT_TRUE(fault) << "no fault reported";
  EXPECT_EQ(fault->what, "frames");
  EXPECT_TRUE(bad.snapshot().unreadable);
  const auto stop0 = Clock::now();
  bad.stop();
  EXPECT_LT(test::seconds_since(stop0), 1.0) << "a backing-off decoder held up the stop";
  EXPECT_FALSE(bad.running());
}

// While posters of the bad channel are asked for from several threads, the idle stopper, the
// good channel's starts and stops and its poster all go on (each well within the poster wait).
TEST(Channels, ABadChannelsPosterHoldsUpNoOtherChannel) {
  ChannelManager m(good_and_bad(), fast_idle());
  m.start_idle_stopper();
  Channel& good = *m.channels()[0];
  Channel& bad = *m.channels()[1];
  std::atomic<bool> done{false};
  std::vector<std::thread> askers;
  for (int i = 0; i < 3; ++i)
    askers.emplace_back([&] {
      while (!done) (void)bad.thumbnail();
    });
  double slowest = 0;
  for (int round = 0; round < 5; ++round) {
    auto t0 = Clock::now();
    ASSERT_TRUE(m.use(good).ok());
    (void)good.thumbnail();
    good.stop();
    slowest = std::max(slowest, test::seconds_since(t0));
  }
  done = true;
  for (auto& t : askers) t.join();
  EXPECT_LT(slowest, 5.0) << "a use, poster and stop of the good channel waited on the bad one";
  EXPECT_TRUE(good.thumbnail().ok());
}

}  // namespace
}  // namespace hdrcast
