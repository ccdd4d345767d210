// The two ways from tone map to JPEG make the same planes and (in whole blocks) the same bytes,
// on every kernel and through the whole pipeline; the measured choice is one, with its figures.
#include "pipeline/path_choice.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <map>

#include "pipeline/frame_hub.h"
#include "pipeline/jpeg_encoder.h"
#include "pipeline/pipeline.h"
#include "rgbe/decoder.h"
#include "support/serve_process.h"
#include "support/test_support.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

class TonePathTest : public ::testing::TestWithParam<KernelIsa> {};

// In whole 16x16 blocks, the planes TurboJPEG makes from the RGBX codes are the fused
// kernel's, sample for sample, and the JPEGs the same bytes. At other sizes TurboJPEG pads the
// RGB rows to whole blocks before it converts and downsamples, where given planes are padded
// after: the edge blocks differ, and only the JPEG's validity is checked there.
TEST_P(TonePathTest, FusedYuvAndTurboJpegsConversionMakeTheSamePlanesAndJpegs) {
  ToneMapper mapper(tone_kernels(GetParam()));
  JpegEncoder encoder;
  tjhandle tj = tjInitCompress();
  ASSERT_NE(tj, nullptr);
  const RgbeToFloatParams decode = rgbe_float_params(RgbeHeader{}, {});
  for (auto [w, h] : {std::pair{97, 31}, std::pair{64, 48}, std::pair{33, 1}, std::pair{1, 9},
                      std::pair{160, 32}}) {
    const RgbeImage rgbe = test::random_rgbe_image(w, h, uint32_t(w * 131 + h));
    for (double adapted : {0.01, 0.18, 40.0}) {
      const ToneKernelParams p = tone_kernel_params(ToneSettings{}, adapted);
      Yuv420Image yuv;
      std::vector<uint8_t> rgbx, fused, split;
      mapper.to_yuv420(rgbe, decode, p, yuv);
      mapper.to_rgbx(rgbe, decode, p, rgbx);
      // TurboJPEG writes whole blocks into each row: strides padded to 16 (Y) and 8 (chroma).
      const int cw = yuv.chroma_width(), ch = yuv.chroma_height();
      const int ys = (w + 15) / 16 * 16, cs = (cw + 7) / 8 * 8;
      std::vector<uint8_t> ty(size_t(ys) * size_t(h) + 64), tu(size_t(cs) * size_t(ch) + 64),
          tv(tu.size());
      unsigned char* planes[3] = {ty.data(), tu.data(), tv.data()};
      int strides[3] = {ys, cs, cs};
      if (w % 16 != 0 || h % 16 != 0) {  // the JPEG only (see above)
        ASSERT_TRUE(encoder.encode_rgbx(rgbx.data(), w, h, 85, split));
        int jw = 0, jh = 0;
        ASSERT_TRUE(test::jpeg_size(std::string(split.begin(), split.end()), jw, jh));
        EXPECT_EQ(jw, w);
        EXPECT_EQ(jh, h);
        continue;
      }
      ASSERT_EQ(0, tjEncodeYUVPlanes(tj, rgbx.data(), w, w * 4, h, TJPF_RGBX, planes, strides,
                                     TJSAMP_420, 0));
      const std::string at =
          std::to_string(w) + "x" + std::to_string(h) + " adapted " + std::to_string(adapted);
      const auto same = [](const FrameBytes& ours, const std::vector<uint8_t>& t, int width,
                           int height, int stride) {
        for (int r = 0; r < height; ++r)
          for (int c = 0; c < width; ++c)
            if (ours[size_t(r) * size_t(width) + size_t(c)] !=
                t[size_t(r) * size_t(stride) + size_t(c)])
              return testing::AssertionFailure() << "row " << r << " column " << c;
        return testing::AssertionSuccess();
      };
      EXPECT_TRUE(same(yuv.y, ty, w, h, ys)) << at;
      EXPECT_TRUE(same(yuv.u, tu, cw, ch, cs)) << at;
      EXPECT_TRUE(same(yuv.v, tv, cw, ch, cs)) << at;
      EXPECT_DOUBLE_EQ(mean_luma(yuv), mean_luma_rgbx(rgbx.data(), w, h)) << at;
      ASSERT_TRUE(encoder.encode(yuv, 85, fused));
      ASSERT_TRUE(encoder.encode_rgbx(rgbx.data(), w, h, 85, split));
      int jw = 0, jh = 0;
      ASSERT_TRUE(test::jpeg_size(std::string(split.begin(), split.end()), jw, jh)) << at;
      EXPECT_EQ(jw, w);
      EXPECT_EQ(jh, h);
      EXPECT_TRUE(fused == split) << at;  // whole blocks here
    }
  }
  tjDestroy(tj);
}

TEST_P(TonePathTest, TheMeasuredChoicesFollowTheirFiguresAndSayWhy) {
  const PathChoice& c = measured_paths(GetParam());
  EXPECT_NE(c.tone, TonePath::measured);
  for (double ms : {c.fused_ms, c.rgbx_ms, c.turbojpeg_ms, c.rgbe_frame_ms, c.float_frame_ms})
    EXPECT_GT(ms, 0);
  EXPECT_EQ(c.tone == TonePath::rgbx_turbojpeg, c.rgbx_ms + c.turbojpeg_ms < 0.97 * c.fused_ms);
  EXPECT_EQ(c.rgbe_frames, c.float_frame_ms >= 0.97 * c.rgbe_frame_ms);
  EXPECT_NE(c.why.find(to_string(c.tone)), std::string::npos) << c.why;
  EXPECT_NE(c.why.find(c.rgbe_frames ? "RGBE frames" : "float frames"), std::string::npos) << c.why;
  EXPECT_EQ(&c, &measured_paths(GetParam()));  // measured once
}

INSTANTIATE_TEST_SUITE_P(Isa, TonePathTest, ::testing::ValuesIn(supported_kernel_isas()),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

// The whole pipeline, each path forced: every frame's JPEG the same, and the state says which.
TEST(TonePathPipeline, EveryFrameIsTheSameEitherWay) {
  const std::string dir = test::temp_path("tone-path-frames");
  ASSERT_TRUE(test::write_random_sequence(dir, 80, 48, 5));  // whole 16x16 blocks
  Scene scene;
  scene.name = "tone-path";
  scene.frames = dir + "/%04d.hdr";
  scene.fps = 30;
  auto frames = resolve_frames(scene);
  ASSERT_TRUE(frames) << frames.error().message;
  std::map<TonePath, std::vector<std::vector<uint8_t>>> jpegs;
  for (TonePath path : {TonePath::fused_yuv, TonePath::rgbx_turbojpeg}) {
    for (bool rgbe_frames : {true, false}) {
      FrameHub hub;
      LiveParamsStore params(LiveParams::from_scene(scene));
      PipelineOptions o;
      o.realtime = false;
      o.encode_always = true;
      o.max_frames = 12;
      o.isa = best_kernel_isa();
      o.tone_path = path;
      o.rgbe_frames = rgbe_frames;
      o.row_helpers = 0;  // a shared key sums its rows in another order from run to run
      std::vector<std::vector<uint8_t>> out;
      o.on_frame = [&out](const EncodedFrame& f, const TraceRow&) { out.push_back(f.jpeg); };
      Pipeline pipeline(scene, *frames, o, hub, params);
      pipeline.start();
      pipeline.wait();
      pipeline.stop();
      EXPECT_EQ(pipeline.snapshot().tone_path, to_string(path));
      EXPECT_EQ(pipeline.snapshot().rgbe_frames, rgbe_frames);
      ASSERT_EQ(out.size(), 12u);
      if (rgbe_frames)
        jpegs[path] = out;
      else
        EXPECT_EQ(out.size(), jpegs[path].size());  // float frames: same count (values may differ
                                                    // below 2^-126, so bytes are not compared)
    }
  }
  const auto& fused = jpegs[TonePath::fused_yuv];
  const auto& split = jpegs[TonePath::rgbx_turbojpeg];
  ASSERT_EQ(fused.size(), split.size());
  for (size_t i = 0; i < fused.size(); ++i) EXPECT_TRUE(fused[i] == split[i]) << "frame " << i;
}

}  // namespace
}  // namespace hdrcast
