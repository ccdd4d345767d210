// The frame cache: kept frames found only under the same key, a full cache keeps what it has,
// a source's newer frame (another curve, a changed file) replaces the one before; through the
// pipeline a loop sends the bytes it made before, byte for byte what it would make again, a file
// rewritten between loops is made anew, and an adaptation's converged loops come from the cache.
#include "pipeline/frame_cache.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "pipeline/frame_hub.h"
#include "pipeline/frame_list.h"
#include "pipeline/pipeline.h"
#include "rgbe/writer.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::shared_ptr<const CachedFrame> frame_of(size_t bytes, uint8_t fill) {
  return std::make_shared<const CachedFrame>(
      CachedFrame{std::vector<uint8_t>(bytes, fill), 16, 8, 100.0});
}

TEST(FrameCache, AFrameIsFoundOnlyUnderTheKeyItWasMadeWith) {
  FrameCache cache(1000);
  FrameCacheKey key;
  key.src = 3;
  key.file = {100, 5};
  key.quality = 85;
  cache.insert(key, frame_of(100, 1));
  ASSERT_TRUE(cache.find(key));
  EXPECT_EQ(cache.find(key)->jpeg[0], 1);
  for (auto change : std::vector<void (*)(FrameCacheKey&)>{
           [](FrameCacheKey& k) { k.src = 4; }, [](FrameCacheKey& k) { k.file.mtime_ns = 6; },
           [](FrameCacheKey& k) { k.file.size = 101; }, [](FrameCacheKey& k) { k.quality = 84; },
           [](FrameCacheKey& k) { k.tone.exposure *= 1.0000001f; },
           [](FrameCacheKey& k) { k.blue_shift = true; },
           [](FrameCacheKey& k) { k.gain_map = true; }}) {
    FrameCacheKey other = key;
    change(other);
    EXPECT_FALSE(cache.find(other));
  }
  const FrameCache::Counts c = cache.counts();
  EXPECT_EQ(c.hits, 2);
  EXPECT_EQ(c.misses, 7);
  EXPECT_EQ(c.entries, 1);
  EXPECT_EQ(c.bytes, 100);
}

TEST(FrameCache, AFullCacheKeepsWhatItHasAndAChangedFileIsReplaced) {
  FrameCache cache(250);
  FrameCacheKey k[3];
  for (int i = 0; i < 3; ++i) {
    k[i].src = i;
    k[i].file = {100, 1};
    cache.insert(k[i], frame_of(100, uint8_t(i)));
  }
  EXPECT_TRUE(cache.find(k[0]));
  EXPECT_TRUE(cache.find(k[1]));
  EXPECT_FALSE(cache.find(k[2])) << "no room: not kept, and nothing evicted for it";
  EXPECT_EQ(cache.counts().bytes, 200);
  // Frame 1's file changed: its old frame goes, the new one takes its room.
  FrameCacheKey changed = k[1];
  changed.file.mtime_ns = 2;
  cache.insert(changed, frame_of(120, 9));
  EXPECT_FALSE(cache.find(k[1]));
  ASSERT_TRUE(cache.find(changed));
  EXPECT_EQ(cache.find(changed)->jpeg[0], 9);
  EXPECT_EQ(cache.counts().bytes, 220);
  EXPECT_EQ(cache.counts().entries, 2);
  // A frame made under another curve (an adaptation converging) takes the place of the one
  // before: a source keeps one frame, and a cache that filled while the curve moved still
  // takes the frames of the curve it settles on.
  FrameCacheKey brighter = k[0];
  brighter.tone.exposure = 2;
  cache.insert(brighter, frame_of(20, 7));
  EXPECT_TRUE(cache.find(brighter));
  EXPECT_FALSE(cache.find(k[0]));
  EXPECT_EQ(cache.counts().entries, 2);
  EXPECT_EQ(cache.counts().bytes, 140);
  cache.clear();
  EXPECT_FALSE(cache.find(k[0]));
  EXPECT_EQ(cache.counts().bytes, 0);
}

// The service's budget bounds several caches together: a frame that would pass it is not kept
// (and counted), and what a cache held comes back as its frames are replaced, cleared or the
// cache goes.
TEST(FrameCacheBudget, CachesThatShareABudgetHoldNoMoreThanItTogether) {
  auto budget = std::make_shared<FrameCacheBudget>(250);
  auto a = std::make_unique<FrameCache>(1000, budget);
  FrameCache b(1000, budget);
  FrameCacheKey k[4];
  for (int i = 0; i < 4; ++i) {
    k[i].src = i;
    k[i].file = {100, 1};
  }
  a->insert(k[0], frame_of(100, 0));
  a->insert(k[1], frame_of(100, 1));
  b.insert(k[2], frame_of(100, 2));
  EXPECT_TRUE(a->find(k[0]) && a->find(k[1]));
  EXPECT_FALSE(b.find(k[2])) << "200 held, 100 more would pass 250";
  EXPECT_EQ(budget->held(), 200u);
  EXPECT_EQ(budget->refused(), 1);
  // A frame replaced by a smaller one gives back the difference: now there is room.
  FrameCacheKey changed = k[1];
  changed.file.mtime_ns = 2;
  a->insert(changed, frame_of(30, 9));
  EXPECT_EQ(budget->held(), 130u);
  b.insert(k[2], frame_of(100, 2));
  EXPECT_TRUE(b.find(k[2]));
  EXPECT_EQ(budget->held(), 230u);
  a.reset();  // a channel stopped: its cache's bytes come back
  EXPECT_EQ(budget->held(), 100u);
  b.insert(k[3], frame_of(150, 3));
  EXPECT_EQ(budget->held(), 250u);
  b.clear();
  EXPECT_EQ(budget->held(), 0u);
  EXPECT_FALSE(budget->take(251)) << "more than the whole budget";
  EXPECT_EQ(budget->refused(), 2);
}

// Many takers at once (ThreadSanitizer runs it): the bytes held never pass the capacity, and
// once everything is given back none are held.
TEST(FrameCacheBudget, ConcurrentTakesNeverPassTheCapacity) {
  FrameCacheBudget budget(1000);
  std::atomic<bool> passed{false};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20000; ++i) {
        const size_t bytes = size_t(1 + (i * 7 + t * 13) % 300);
        if (!budget.take(bytes)) continue;
        if (budget.held() > budget.capacity()) passed = true;
        budget.give_back(bytes);
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_FALSE(passed);
  EXPECT_EQ(budget.held(), 0u);
}

constexpr int kLoopFrames = 16;

void write_frame(const fs::path& path, uint32_t seed) {
  ASSERT_TRUE(write_rgbe_file(path.string(), test::random_float_image(32, 16, seed, -4, 4)));
}

struct Loops {
  std::vector<std::vector<uint8_t>> jpegs;  // by output frame
  std::vector<TraceRow> rows;
  PipelineSnapshot snapshot;
};

// Plays `loops` loops of the folder's frames unpaced with a fixed exposure; `at_frame(i)` is
// called as output frame i is published.
Loops play_loops(const fs::path& dir, int loops, size_t cache_bytes,
                 const std::function<void(int64_t, Pipeline&)>& at_frame = {},
                 AdaptMode mode = AdaptMode::none) {
  Scene scene;
  scene.name = "loops";
  scene.frames = (dir / "%04d.hdr").string();
  scene.adaptation.mode = mode;
  scene.adaptation.speed_up = scene.adaptation.speed_down = 40;
  PipelineOptions o;
  o.realtime = false;
  o.encode_always = true;
  o.pin_threads = false;
  o.isa = best_kernel_isa();
  o.max_frames = int64_t(loops) * kLoopFrames;
  o.frame_cache_bytes = cache_bytes;
  Loops out;
  std::mutex m;
  Pipeline* pipeline = nullptr;
  o.on_frame = [&](const EncodedFrame& f, const TraceRow& r) {
    std::lock_guard lock(m);
    out.jpegs.push_back(f.jpeg);
    out.rows.push_back(r);
    if (at_frame) at_frame(r.frame, *pipeline);
  };
  auto frames = resolve_frames(scene);
  EXPECT_TRUE(frames);
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  Pipeline p(scene, *frames, o, hub, params);
  pipeline = &p;
  p.start();
  EXPECT_TRUE(p.wait_for(60s));
  p.stop();
  out.snapshot = p.snapshot();
  return out;
}

TEST(FrameCachePipeline, ALoopSendsTheBytesItMadeAndARewrittenFileIsMadeAnew) {
  const fs::path dir = test::temp_path("cache-loops");
  fs::create_directories(dir);
  for (int i = 0; i < kLoopFrames; ++i)
    write_frame(dir / fmt::format("{:04d}.hdr", i), uint32_t(i));
  const Loops plain = play_loops(dir, 3, 0);
  const Loops cached = play_loops(dir, 3, size_t(64) << 20);
  ASSERT_EQ(plain.jpegs.size(), size_t(3 * kLoopFrames));
  ASSERT_EQ(cached.jpegs.size(), plain.jpegs.size());
  for (size_t i = 0; i < plain.jpegs.size(); ++i)
    EXPECT_EQ(cached.jpegs[i], plain.jpegs[i]) << "output frame " << i;
  EXPECT_EQ(plain.snapshot.cache_hits, 0);
  EXPECT_EQ(cached.snapshot.cache_misses, kLoopFrames) << "the first loop made every frame";
  EXPECT_EQ(cached.snapshot.cache_hits, 2 * kLoopFrames);
  EXPECT_EQ(cached.snapshot.encoded, kLoopFrames) << "and the encoder no more";
  EXPECT_EQ(cached.snapshot.cache_entries, kLoopFrames);
  EXPECT_EQ(cached.snapshot.frames_in, kLoopFrames) << "each file decoded once";
  // (The decoder may have gone on into a fourth loop before the run ended.)
  EXPECT_GE(cached.snapshot.cache_decodes_left, 2 * kLoopFrames);
  EXPECT_GT(cached.snapshot.cache_bytes, 0);

  // The last frame's file rewritten early in the second loop (the decoder is at most the
  // decoded and mapped slots, 8 frames, and the frames being worked on ahead of the output):
  // the second loop makes it anew, the third sends that again.
  const fs::path last = dir / fmt::format("{:04d}.hdr", kLoopFrames - 1);
  bool rewritten = false;
  const Loops changed = play_loops(dir, 3, size_t(64) << 20, [&](int64_t frame, Pipeline&) {
    if (frame == kLoopFrames + 1 && !rewritten) {
      // A later time than the first read's, whatever the file system's clock granularity.
      write_frame(last, 999);
      fs::last_write_time(last, fs::last_write_time(last) + 1s);
      rewritten = true;
    }
  });
  ASSERT_EQ(changed.jpegs.size(), size_t(3 * kLoopFrames));
  const Loops reference = play_loops(dir, 1, 0);  // the rewritten frames, no cache
  const size_t first = kLoopFrames - 1, second = 2 * kLoopFrames - 1, third = 3 * kLoopFrames - 1;
  EXPECT_EQ(changed.jpegs[first], plain.jpegs[first]) << "the old picture, before the rewrite";
  EXPECT_EQ(changed.jpegs[second], reference.jpegs[first]) << "the new picture";
  EXPECT_NE(changed.jpegs[second], plain.jpegs[first]);
  EXPECT_EQ(changed.jpegs[third], changed.jpegs[second]);
  EXPECT_EQ(changed.snapshot.cache_misses, kLoopFrames + 1);
}

TEST(FrameCachePipeline, AnAdaptationThatReachesItsOrbitIsSentFromTheCacheByteForByte) {
  const fs::path dir = test::temp_path("cache-orbit");
  fs::create_directories(dir);
  for (int i = 0; i < kLoopFrames; ++i)
    write_frame(dir / fmt::format("{:04d}.hdr", i), uint32_t(100 + i));
  const int loops = 12;
  const Loops plain = play_loops(dir, loops, 0, {}, AdaptMode::exp);
  const Loops cached = play_loops(dir, loops, size_t(64) << 20, {}, AdaptMode::exp);
  ASSERT_EQ(cached.jpegs.size(), plain.jpegs.size());
  for (size_t i = 0; i < plain.jpegs.size(); ++i)
    EXPECT_EQ(cached.jpegs[i], plain.jpegs[i]) << "output frame " << i;
  // The exposure repeats exactly once the adaptation has converged: later loops are kept
  // frames, their decode left out and their key the one metered the first time.
  EXPECT_GT(cached.snapshot.cache_hits, kLoopFrames);
  EXPECT_GT(cached.snapshot.cache_decodes_left, kLoopFrames);
  EXPECT_LT(cached.snapshot.frames_in, loops * kLoopFrames);
}

TEST(FrameCachePipeline, AFrameLeftUndecodedIsDecodedLateWhenItsPixelsAreNeeded) {
  const fs::path dir = test::temp_path("cache-late");
  fs::create_directories(dir);
  for (int i = 0; i < kLoopFrames; ++i)
    write_frame(dir / fmt::format("{:04d}.hdr", i), uint32_t(200 + i));
  const Loops plain = play_loops(dir, 4, 0);
  // The stability measures come on in the third loop: the frames the decoder left to the cache
  // are decoded by the map stage, and measured.
  const Loops late = play_loops(dir, 4, size_t(64) << 20, [](int64_t frame, Pipeline& p) {
    if (frame == 2 * kLoopFrames) p.want_stability(600);
  });
  ASSERT_EQ(late.jpegs.size(), plain.jpegs.size());
  for (size_t i = 0; i < plain.jpegs.size(); ++i)
    EXPECT_EQ(late.jpegs[i], plain.jpegs[i]) << "output frame " << i;
  EXPECT_GT(late.snapshot.cache_decodes_left, 0);
  EXPECT_TRUE(std::isfinite(late.rows.back().out_log2_mean)) << "measured, from its pixels";
  EXPECT_EQ(late.snapshot.unchanged, 0);
  EXPECT_TRUE(late.snapshot.failed.empty());
}

}  // namespace
}  // namespace hdrcast
