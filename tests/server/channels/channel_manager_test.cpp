// ChannelManager in this process: a channel starts on use and its pipeline's threads and frame
// go when it idles; max_active makes room by stopping an unwatched channel and refuses when all
// are watched; controls and parameters stay with their channel; and starts, stops, attaches
// and reads from many threads at once (the ThreadSanitizer suite runs this).
#include "channels/channel_manager.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using namespace std::chrono_literals;

int threads_of_this_process() {
  const std::string status = test::read_file_text("/proc/self/status");
  const auto at = status.find("Threads:");
  return at == std::string::npos ? 0 : std::atoi(status.c_str() + at + 8);
}

std::vector<LibraryScene> tiny_channels(int count) {
  const std::string root = test::temp_path("channels");
  std::vector<std::string> sources;
  for (int i = 0; i < count; ++i) {
    const std::string dir = root + "/ch" + std::to_string(i);
    EXPECT_TRUE(test::write_random_sequence(dir, 32 + 8 * i, 16, 4));
    sources.push_back(dir);
  }
  auto library = load_scene_library(sources);
  EXPECT_TRUE(library.ok()) << library.error().message;
  return library.ok() ? std::move(library->scenes) : std::vector<LibraryScene>{};
}

ChannelManagerOptions options(int max_active, std::chrono::milliseconds idle) {
  ChannelManagerOptions o;
  o.max_active = max_active;
  o.idle_stop = idle;
  o.isa = best_kernel_isa();
  return o;
}

TEST(Channels, AChannelStartsOnUseAndIdlingReleasesItsThreadsAndFrame) {
  ChannelManager m(tiny_channels(2), options(4, 200ms));
  ASSERT_TRUE(m.validate().ok());
  m.start_idle_stopper();
  Channel& c = *m.find("ch1");
  const int before = threads_of_this_process();
  EXPECT_FALSE(c.running());
  ASSERT_TRUE(m.use(c, true).ok());
  EXPECT_TRUE(c.running());
  EXPECT_EQ(m.active(), 1);
  EXPECT_GE(threads_of_this_process(), before + 4) << "decode, map, row helper, two encoders";
  ASSERT_NE(c.hub().wait_newer(0, 10s), nullptr) << "a watched channel encodes";
  EXPECT_EQ(c.hub().latest()->width, 40);
  std::this_thread::sleep_for(400ms);  // longer than the idle time: a viewer keeps it running
  EXPECT_TRUE(c.running());
  m.detach(c);
  ASSERT_TRUE(test::wait_for([&] { return !c.running(); })) << "idle for longer than idle_stop";
  EXPECT_EQ(c.hub().latest(), nullptr) << "a stopped channel holds no frame";
  EXPECT_TRUE(test::wait_for([&] { return threads_of_this_process() <= before; }))
      << threads_of_this_process() << " threads, " << before << " before";
  EXPECT_EQ(c.starts(), 1);
  ASSERT_TRUE(m.use(c).ok());
  EXPECT_EQ(c.starts(), 2) << "it starts again for the next viewer";
}

TEST(Channels, MaxActiveStopsAnUnwatchedChannelAndRefusesWhenAllAreWatched) {
  ChannelManager m(tiny_channels(3), options(2, 0ms));
  Channel &a = *m.find("ch0"), &b = *m.find("ch1"), &c = *m.find("ch2");
  ASSERT_TRUE(m.use(a, true).ok());
  ASSERT_TRUE(m.use(b, true).ok());
  auto refused = m.use(c, true);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::limit);
  EXPECT_NE(refused.error().message.find("--max-active"), std::string::npos);
  EXPECT_FALSE(c.running());
  m.detach(a);
  ASSERT_TRUE(m.use(c, true).ok()) << "a, unwatched, makes room";
  EXPECT_FALSE(a.running());
  EXPECT_TRUE(b.running());
  EXPECT_EQ(m.active(), 2);
}

TEST(Channels, ParamsAndControlsStayWithTheirChannelAcrossAStop) {
  ChannelManager m(tiny_channels(2), options(4, 0ms));
  Channel &a = *m.find("ch0"), &b = *m.find("ch1");
  LiveParams p = *a.params().snapshot();
  p.middle_grey = 0.5;
  a.params().publish(p);
  a.pause();
  EXPECT_EQ(b.params().snapshot()->middle_grey, 0.18);
  ASSERT_TRUE(m.use(a).ok());
  EXPECT_TRUE(a.snapshot().paused) << "a pause given while stopped holds at the start";
  EXPECT_FALSE(b.snapshot().paused);
  a.stop();
  EXPECT_EQ(a.params().snapshot()->middle_grey, 0.5);
  EXPECT_TRUE(a.snapshot().paused);
}

TEST(Channels, StartsAndStopsFromManyThreadsUnderLoad) {
  ChannelManager m(tiny_channels(4), options(2, 30ms));
  m.start_idle_stopper();
  std::atomic<int> started{0}, refused{0}, frames{0};
  std::atomic<bool> reading{true};
  std::thread reader([&] {  // what /api/channels and /metrics do, all the while
    while (reading.load())
      for (const auto& c : m.channels()) {
        const PipelineSnapshot s = c->snapshot();
        EXPECT_GE(s.frames_out, 0);
        (void)c->running();
        (void)c->trace(5);
        if (c->hub().latest()) ++frames;
      }
  });
  std::vector<std::thread> viewers;
  for (int t = 0; t < 4; ++t)
    viewers.emplace_back([&, t] {
      std::mt19937 rng{uint32_t(t)};
      for (int i = 0; i < 60; ++i) {
        Channel& c = *m.channels()[rng() % 4];
        const bool attach = rng() % 2 == 0;
        if (auto r = m.use(c, attach); !r) {
          EXPECT_EQ(r.error().code, ErrorCode::limit) << r.error().message;
          ++refused;
          continue;
        }
        ++started;
        if (attach) {
          c.hub().wait_newer(0, 50ms);
          m.detach(c);
        } else if (rng() % 3 == 0) {
          c.stop();  // as stop_all does, racing the others
        }
      }
    });
  for (auto& v : viewers) v.join();
  reading = false;
  reader.join();
  EXPECT_GT(started.load(), 0);
  EXPECT_LE(m.active(), 2);
  m.stop_all();
  EXPECT_EQ(m.active(), 0);
  for (const auto& c : m.channels()) EXPECT_EQ(c->viewers(), 0);
}

// The service's frame-cache budget bounds every running channel's cache together: two
// channels whose loops would hold more than it keep no more than it, count the frames they
// could not keep, and give everything back when they stop.
TEST(Channels, RunningChannelsFrameCachesHoldNoMoreThanTheServiceBudget) {
  ChannelManagerOptions o = options(4, 0ms);
  o.frame_cache_bytes = size_t(1) << 20;
  o.frame_cache_total_bytes = 2000;  // two or three of these JPEGs, of eight
  auto channels = tiny_channels(2);
  for (LibraryScene& c : channels) c.scene.adaptation.mode = AdaptMode::none;  // loops repeat
  ChannelManager m(std::move(channels), o);
  Channel &a = *m.find("ch0"), &b = *m.find("ch1");
  ASSERT_TRUE(m.use(a, true).ok());
  ASSERT_TRUE(m.use(b, true).ok());
  const FrameCacheBudget& budget = m.frame_cache_budget();
  EXPECT_EQ(budget.capacity(), 2000u);
  ASSERT_TRUE(test::wait_for([&] {
    EXPECT_LE(budget.held(), budget.capacity());
    return budget.refused() > 0 && a.snapshot().cache_hits + b.snapshot().cache_hits > 0;
  })) << budget.held()
      << " bytes held, " << budget.refused() << " refused, hits " << a.snapshot().cache_hits
      << " and " << b.snapshot().cache_hits;
  EXPECT_GT(budget.held(), 0u);
  m.detach(a);
  m.detach(b);
  m.stop_all();
  EXPECT_EQ(budget.held(), 0u) << "a stopped channel's cache gives its bytes back";
}

}  // namespace
}  // namespace hdrcast
