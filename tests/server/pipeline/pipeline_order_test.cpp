// The pipeline with one and with two JPEG encoders: every output frame is published once, in
// order, with consecutive sequence numbers, and the trace holds the same rows in the same order.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <mutex>

#include "generate/procedural_sky.h"
#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"
#include "rgbe/writer.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

class PipelineOrder : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_path("order");
    std::filesystem::create_directories(dir_);
    FloatImage sky;
    render_sky(SkyParams{}, 160, 90, sky);
    for (int i = 0; i < 7; ++i) {
      FloatImage f = sky;
      for (float& v : f.rgb) v *= float(std::exp2(i - 3));  // the key moves every frame
      ASSERT_TRUE(write_rgbe_file((dir_ / fmt::format("f{}.hdr", i)).string(), f));
    }
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  static std::filesystem::path dir_;
};
std::filesystem::path PipelineOrder::dir_;

TEST_P(PipelineOrder, EveryFrameIsPublishedOnceInOrder) {
  Scene scene;
  scene.name = "order";
  scene.frames = (dir_ / "f%d.hdr").string();
  scene.fps = 30;
  auto frames = resolve_frames(scene);
  ASSERT_TRUE(frames) << frames.error().message;
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  PipelineOptions o;
  o.realtime = false;
  o.encode_always = true;
  o.max_frames = 300;
  o.encoders = GetParam();
  o.isa = best_kernel_isa();
  std::mutex mutex;  // on_frame is documented as one call at a time; the test checks it too
  bool inside = false, overlapped = false;
  std::vector<int64_t> order, sequences;
  std::vector<double> adapted;
  int bad_jpegs = 0;
  tjhandle tj = tjInitDecompress();
  o.on_frame = [&](const EncodedFrame& f, const TraceRow& row) {
    std::lock_guard lock(mutex);
    overlapped |= inside;
    inside = true;
    order.push_back(row.frame);
    sequences.push_back(f.sequence);
    adapted.push_back(row.adapted);
    int w = 0, h = 0, sub = 0, space = 0;
    if (f.jpeg.empty() ||
        tjDecompressHeader3(tj, f.jpeg.data(), (unsigned long)f.jpeg.size(), &w, &h, &sub,
                            &space) != 0 ||
        w != 160 || h != 90 || f.frame != row.frame)
      ++bad_jpegs;
    inside = false;
  };
  Pipeline pipeline(scene, *frames, o, hub, params);
  pipeline.start();
  pipeline.wait();
  pipeline.stop();
  tjDestroy(tj);
  ASSERT_EQ(order.size(), 300u);
  EXPECT_FALSE(overlapped);
  EXPECT_EQ(bad_jpegs, 0);
  for (size_t i = 0; i < order.size(); ++i) {
    ASSERT_EQ(order[i], int64_t(i)) << "published out of order";
    ASSERT_EQ(sequences[i], int64_t(i) + 1);
  }
  const auto rows = pipeline.trace().last(1000);
  ASSERT_EQ(rows.size(), order.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].frame, int64_t(i));
    ASSERT_EQ(rows[i].adapted, adapted[i]);
  }
  EXPECT_EQ(pipeline.snapshot().frames_out, 300);
  EXPECT_EQ(pipeline.snapshot().encoded, 300);
}

INSTANTIATE_TEST_SUITE_P(Encoders, PipelineOrder, ::testing::Values(1, 2),
                         [](const auto& param_info) {
                           return fmt::format("{}_encoders", param_info.param);
                         });

}  // namespace
}  // namespace hdrcast
