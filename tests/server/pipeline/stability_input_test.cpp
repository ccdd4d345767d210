// The stability measures' input series comes from the frames themselves: with an estimated key
// (subsampled, robust) it is each frame's exact mean log luminance over every pixel, against a
// step-by-step double reference; a pattern that moves across the key's samples makes the key
// flicker, and the measure says so when the output flickers with it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <vector>

#include "key/key_meter.h"
#include "pipeline/frame_hub.h"
#include "pipeline/frame_list.h"
#include "pipeline/pipeline.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"
#include "stability/temporal_incoherence.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr int kWidth = 64, kHeight = 32, kFrames = 32;

// A dim field with bright vertical lines on every 4th column, moved one column a frame: the
// mean over every pixel is the same in every frame, while a key of every 4th pixel sees the
// lines in one frame of four.
FloatImage moving_lines(int frame) {
  FloatImage img;
  img.resize(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const float v = (x % 4 == frame % 4) ? 0.4f : 0.05f + 0.001f * float((x * 7 + y * 3) % 11);
      float* p = img.row(y) + 3 * size_t(x);
      p[0] = v;
      p[1] = 0.9f * v;
      p[2] = 0.8f * v;
    }
  return img;
}

struct Played {
  std::vector<TraceRow> rows;
  std::vector<double> reference_log2;  // per source frame, log2 of the double reference key
};

Played play(const KeySettings& key, AdaptMode mode) {
  const fs::path dir =
      test::temp_path(fmt::format("lines-{}-{}-{}", key.subsample, key.ignore_dark, int(mode)));
  fs::create_directories(dir);
  Played p;
  RgbeDecoder decoder(*test::kernels_under_test());
  for (int f = 0; f < kFrames; ++f) {
    const std::string path = (dir / fmt::format("{:04d}.hdr", f)).string();
    EXPECT_TRUE(write_rgbe_file(path, moving_lines(f)));
    FloatImage decoded;  // the frame as the pipeline's decode gives it
    EXPECT_TRUE(decoder.decode_file(path, decoded));
    p.reference_log2.push_back(std::log2(reference_key(decoded, key.delta)));
  }
  Scene scene;
  scene.name = "lines";
  scene.frames = (dir / "%04d.hdr").string();
  scene.loop = false;
  scene.key = key;
  scene.adaptation.mode = mode;
  scene.adaptation.speed_up = scene.adaptation.speed_down = 200;  // follows the key at once
  scene.adaptation.smoothing = 0;
  PipelineOptions o;
  o.realtime = false;
  o.encode_always = true;
  o.pin_threads = false;
  o.stability = true;
  o.isa = best_kernel_isa();
  o.max_frames = kFrames;
  std::mutex m;
  o.on_frame = [&](const EncodedFrame&, const TraceRow& r) {
    std::lock_guard lock(m);
    p.rows.push_back(r);
  };
  auto frames = resolve_frames(scene);
  EXPECT_TRUE(frames);
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  Pipeline pipeline(scene, *frames, o, hub, params);
  pipeline.start();
  EXPECT_TRUE(pipeline.wait_for(60s));
  pipeline.stop();
  std::lock_guard lock(m);
  return p;
}

double mean_of(const std::vector<TraceRow>& rows, double TraceRow::*field) {
  double sum = 0;
  int n = 0;
  for (const TraceRow& r : rows)
    if (std::isfinite(r.*field)) {
      sum += r.*field;
      ++n;
    }
  return n ? sum / n : double(NAN);
}

TEST(StabilityInput, WithAnEstimatedKeyTheInputSeriesIsTheFramesExactMean) {
  KeySettings subsampled;
  subsampled.subsample = 4;
  KeySettings robust;
  robust.ignore_dark = 0.1;
  robust.ignore_bright = 0.1;
  for (const KeySettings& key : {KeySettings{}, subsampled, robust}) {
    const Played p = play(key, AdaptMode::exp);
    ASSERT_EQ(p.rows.size(), size_t(kFrames));
    IncoherenceSeries in{}, out{};
    for (size_t i = 0; i < p.rows.size(); ++i) {
      const TraceRow& r = p.rows[i];
      const double reference = p.reference_log2[size_t(r.src_frame)];
      EXPECT_NEAR(r.in_log2_mean, reference, 1e-5)
          << "frame " << i << " subsample " << key.subsample;
      // The global measure of the window ending here, step by step from the reference.
      for (int k = 0; k + 1 < kIncoherenceWindow; ++k) {
        in[size_t(k)] = in[size_t(k) + 1];
        out[size_t(k)] = out[size_t(k) + 1];
      }
      in.back() = reference * std::log10(2.0);
      out.back() = r.out_log2_mean * std::log10(2.0);
      if (i + 1 >= size_t(kIncoherenceWindow))
        EXPECT_NEAR(r.incoherence, window_incoherence_reference(in, out), 1e-6) << i;
      else
        EXPECT_TRUE(std::isnan(r.incoherence)) << i;
    }
    if (!key.estimated()) {
      for (const TraceRow& r : p.rows)
        EXPECT_NEAR(r.in_log2_mean, std::log2(r.key), 1e-9) << "the exact key is the series";
    }
  }
}

TEST(StabilityInput, AKeyFlickeringOnAMovingPatternIsIncoherentWhenTheOutputFollowsIt) {
  KeySettings subsampled;
  subsampled.subsample = 4;
  const Played every = play(KeySettings{}, AdaptMode::exp);
  const Played sampled = play(subsampled, AdaptMode::exp);
  const Played fixed = play(subsampled, AdaptMode::none);
  double key_min = INFINITY, key_max = 0;
  for (const TraceRow& r : sampled.rows) {
    key_min = std::min(key_min, r.key);
    key_max = std::max(key_max, r.key);
  }
  EXPECT_GT(key_max / key_min, 4.0) << "the lines are in every 4th frame's samples";
  // Every pixel metered: a steady key, a steady output, coherent.
  EXPECT_LT(mean_of(every.rows, &TraceRow::incoherence), 1e-3);
  // The output follows the flickering key while the frames stay the same: incoherent.
  EXPECT_GT(mean_of(sampled.rows, &TraceRow::incoherence), 0.1);
  // A fixed exposure: the key flickers but nothing on screen does, and the measure says so.
  EXPECT_LT(mean_of(fixed.rows, &TraceRow::incoherence), 1e-3);
}

}  // namespace
}  // namespace hdrcast
