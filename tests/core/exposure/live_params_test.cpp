// Live parameters swap whole (no torn snapshot under a concurrent writer), and the exposure
// controller gives the trace's values per frame and leaves out the key when it should.
#include "exposure/live_params.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "exposure/exposure_controller.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

TEST(LiveParams, ASnapshotIsNeverHalfOfAnUpdate) {
  LiveParams start;
  start.middle_grey = start.white = start.exposure_bias = start.speed_up = start.speed_down = 0;
  LiveParamsStore store(start);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int i = 1; i < 20000; ++i) {
      LiveParams p;
      p.middle_grey = p.white = p.exposure_bias = p.speed_up = p.speed_down = double(i);
      p.quality = i % 100 + 1;
      store.publish(p);
    }
    stop = true;
  });
  size_t reads = 0, torn = 0;
  while (!stop || reads < 1000) {
    const auto s = store.snapshot();
    torn += !(s->middle_grey == s->white && s->white == s->exposure_bias &&
              s->exposure_bias == s->speed_down);
    ++reads;
  }
  writer.join();
  EXPECT_EQ(torn, 0u) << "of " << reads << " reads";
  EXPECT_EQ(store.snapshot()->middle_grey, 19999.0);
}

TEST(LiveParams, RoundTripThroughTheScene) {
  Scene s;
  s.tonemap.middle_grey = 0.5;
  s.adaptation.mode = AdaptMode::asym;
  LiveParams p = LiveParams::from_scene(s);
  p.exposure_bias = -1.5;
  Scene t;
  p.apply_to(t);
  EXPECT_EQ(t.tonemap.middle_grey, 0.5);
  EXPECT_EQ(t.tonemap.exposure_bias, -1.5);
  EXPECT_EQ(t.adaptation.mode, AdaptMode::asym);
}

TEST(ExposureController, ReportsKeyTargetAdaptedAndExposureAndSkipsTheKeyWhenFixed) {
  HDRCAST_KERNELS_OR_SKIP(k);
  Scene scene;
  FloatImage frame;
  frame.resize(32, 16);
  std::fill(frame.rgb.begin(), frame.rgb.end(), 2.0f);
  ExposureController c(key_kernels(k->isa));
  const FrameExposure first = c.advance(frame, 0, scene);
  EXPECT_NEAR(first.key, 2.0, 1e-4);
  EXPECT_EQ(first.adapted, first.key);  // the first frame starts adapted
  EXPECT_NEAR(first.exposure, 0.18 / first.adapted, 1e-12);
  std::fill(frame.rgb.begin(), frame.rgb.end(), 20.0f);
  const FrameExposure second = c.advance(frame, 1.0 / 30, scene, /*key_changed=*/false);
  EXPECT_EQ(second.key, first.key) << "an unchanged frame is not measured again";
  const FrameExposure third = c.advance(frame, 1.0 / 30, scene);
  EXPECT_NEAR(third.key, 20.0, 1e-3);
  EXPECT_GT(third.target, second.target);
  Scene fixed = scene;
  fixed.adaptation.mode = AdaptMode::none;
  fixed.adaptation.fixed_key = 0.5;
  ExposureController f(key_kernels(k->isa));
  const FrameExposure none = f.advance(frame, 1.0 / 30, fixed);
  EXPECT_EQ(none.key, 0.0);  // no key computed at all
  EXPECT_EQ(none.adapted, 0.5);
  fixed.tonemap.exposure_bias = 1.0;
  EXPECT_NEAR(f.advance(frame, 1.0 / 30, fixed).exposure, 0.18 / 0.5 * 2, 1e-12);
}

}  // namespace
}  // namespace hdrcast
