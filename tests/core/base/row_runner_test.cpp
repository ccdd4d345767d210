// Sharing a frame's rows (RowRunner) changes nothing: the key, the tone map (with bloom) and
// the shader give the same bits when bands run out of order on several workers.
#include "base/row_runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "envmap/cube_map.h"
#include "envmap/renderer.h"
#include "generate/procedural_sky.h"
#include "key/key_meter.h"
#include "support/envmap_support.h"
#include "support/test_support.h"
#include "tonemap/effects.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

// Runs the bands in a seeded random order, on three pretend workers in turn, and records
// which items were covered.
class ShuffledRows final : public RowRunner {
 public:
  explicit ShuffledRows(uint32_t seed) : rng_(seed) {}
  int workers() const override { return 3; }
  void run(int count, int band, const Body& body) override {
    std::vector<int> starts;
    for (int b = 0; b < count; b += band) starts.push_back(b);
    std::shuffle(starts.begin(), starts.end(), rng_);
    covered.clear();
    for (size_t i = 0; i < starts.size(); ++i) {
      const int end = std::min(count, starts[i] + band);
      body(starts[i], end, int(i % 3));
      for (int k = starts[i]; k < end; ++k) covered.insert(k);
    }
    ++runs;
  }
  std::set<int> covered;
  int runs = 0;

 private:
  std::mt19937 rng_;
};

TEST(RowRunner, SerialRowsCoverEveryItemOnceInOrder) {
  SerialRows serial;
  std::vector<int> seen;
  serial.run(23, 5, [&](int b, int e, int worker) {
    EXPECT_EQ(worker, 0);
    for (int k = b; k < e; ++k) seen.push_back(k);
  });
  ASSERT_EQ(seen.size(), 23u);
  for (int k = 0; k < 23; ++k) EXPECT_EQ(seen[size_t(k)], k);
}

TEST(RowRunner, SharedKeyIsTheSerialKeyBitForBit) {
  HDRCAST_KERNELS_OR_SKIP(k);
  const FloatImage img = test::random_float_image(301, 203, 5, -20, 20);
  KeyMeter serial(key_kernels(k->isa)), shared(key_kernels(k->isa));
  for (int sub : {1, 2, 3}) {
    KeyOptions o;
    o.subsample = sub;
    ShuffledRows rows{uint32_t(sub)};
    const double a = serial.measure(img, o), b = shared.measure(img, o, &rows);
    EXPECT_EQ(a, b) << "subsample " << sub;
    EXPECT_EQ(rows.runs, 1);
    EXPECT_EQ(int(rows.covered.size()), (img.height + sub - 1) / sub);
  }
}

TEST(RowRunner, SharedToneMapIsTheSerialOneWithAndWithoutBloom) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage sky;
  render_sky(SkyParams{}, 257, 143, sky);  // odd: the last row pairs with itself
  for (float& v : sky.rgb) v *= 40.0f;     // bright enough for the bright pass
  Bloom bloom;
  bloom.compute(sky, 0.5, BloomSettings{});
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 2.0);
  const Bloom* blooms[] = {nullptr, &bloom};
  for (const Bloom* b : blooms) {
    ToneMapper serial(tone_kernels(k->isa)), shared(tone_kernels(k->isa));
    Yuv420Image a, c;
    ShuffledRows rows(7);
    serial.to_yuv420(sky, p, a, b);
    shared.to_yuv420(sky, p, c, b, &rows);
    EXPECT_EQ(int(rows.covered.size()), (sky.height + 1) / 2);
    EXPECT_EQ(a.y, c.y) << (b ? "bloom" : "plain");
    EXPECT_EQ(a.u, c.u);
    EXPECT_EQ(a.v, c.v);
  }
}

TEST(RowRunner, SharedRgbeKeyAndToneMapAreTheSerialOnes) {
  HDRCAST_KERNELS_OR_SKIP(k);
  const RgbeImage img = test::random_rgbe_image(203, 111, 9);
  const RgbeToFloatParams d;
  KeyMeter serial_key(key_kernels(k->isa)), shared_key(key_kernels(k->isa));
  ShuffledRows rows{11};
  EXPECT_EQ(serial_key.measure(img, d, KeyOptions{}),
            shared_key.measure(img, d, KeyOptions{}, &rows));
  ToneMapper serial(tone_kernels(k->isa)), shared(tone_kernels(k->isa));
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.5);
  Yuv420Image a, b;
  serial.to_yuv420(img, d, p, a);
  shared.to_yuv420(img, d, p, b, &rows);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
}

TEST(RowRunner, SharedShaderRowsAreTheSerialImage) {
  CubeMapBuilder builder(rgbe_kernels(KernelIsa::scalar));
  CubeMap cube;
  builder.build(test::environment_of(64, 32, test::direction_colour), 16, RgbeToFloatParams{}, true,
                cube);
  EnvmapSettings s;
  s.width = 61;
  s.height = 37;
  const EnvmapRenderer renderer(s, envmap_kernels(best_kernel_isa()));
  FloatImage a, b;
  ShuffledRows rows(3);
  renderer.render(cube, 0.5, a);
  renderer.render(cube, 0.5, b, &rows);
  EXPECT_EQ(int(rows.covered.size()), s.height);
  EXPECT_EQ(a.rgb, b.rgb);
}

}  // namespace
}  // namespace hdrcast
