// The sample-sequence generators: same bytes for a seed, and the luminance each one claims.
#include "generate/sequence_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <span>

#include "key/key_meter.h"
#include "rgbe/decoder.h"

namespace hdrcast {
namespace {

uint64_t fnv1a(std::span<const uint8_t> bytes, uint64_t h = 14695981039346656037ull) {
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

GeneratorRequest request(int w, int h, int frames, uint64_t seed = 1) {
  GeneratorRequest r;
  r.width = w;
  r.height = h;
  r.frames = frames;
  r.fps = 30;
  r.seed = seed;
  return r;
}

uint64_t sequence_hash(const SequenceGenerator& g, const GeneratorRequest& r) {
  uint64_t h = 14695981039346656037ull;
  RgbeImage frame;
  for (int i = 0; i < r.frames; ++i) {
    g.render(r, i, frame);
    h = fnv1a(frame.bytes, h);
  }
  return h;
}

FloatImage decoded(const SequenceGenerator& g, const GeneratorRequest& r, int index) {
  RgbeImage rgbe;
  g.render(r, index, rgbe);
  FloatImage f;
  rgbe_image_to_float(rgbe, rgbe_float_params(RgbeHeader{}, {}), rgbe_kernels(KernelIsa::scalar),
                      f);
  return f;
}

std::vector<double> keys(const SequenceGenerator& g, const GeneratorRequest& r) {
  std::vector<double> k;
  for (int i = 0; i < r.frames; ++i) k.push_back(reference_key(decoded(g, r, i)));
  return k;
}

const SequenceGenerator& gen(const char* name) {
  const SequenceGenerator* g = find_sequence_generator(name);
  EXPECT_NE(g, nullptr) << name;
  return *g;
}

// Pinned hashes of 48x24, 5 frames, seed 1: a change here is a change of every sample's bytes.
TEST(SequenceGenerators, WriteTheSameBytesForTheSameSeed) {
  const std::map<std::string, uint64_t> pinned = {
#include "data/generator_hashes.inc"
  };
  for (const auto& g : sequence_generators()) {
    const GeneratorRequest r = request(48, 24, 5);
    const uint64_t h = sequence_hash(g, r);
    EXPECT_EQ(h, sequence_hash(g, r)) << g.name;
    EXPECT_NE(h, sequence_hash(g, request(48, 24, 5, 2))) << g.name << ": the seed changes nothing";
    ASSERT_TRUE(pinned.count(std::string(g.name))) << g.name << " has no pinned hash; it is " << h;
    EXPECT_EQ(h, pinned.at(std::string(g.name))) << g.name << " now writes other bytes";
  }
}

TEST(SequenceGenerators, SkyDaySunIsAbout1e5TimesTheShadowedGroundAtNoon) {
  const auto r = request(256, 128, 120);
  const FloatImage noon = decoded(gen("sky-day"), r, 119);
  double ground_min = 1e30;
  for (int y = noon.height / 2 + 2; y < noon.height; ++y)
    for (int x = 0; x < noon.width; ++x) {
      const float* p = noon.row(y) + 3 * x;
      ground_min =
          std::min(ground_min, kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]));
    }
  const double ratio = max_luminance(noon) / ground_min;
  EXPECT_GT(ratio, 1e5);
  EXPECT_LT(ratio, 1e7);
  // The sun climbs: the key grows from dawn to noon.
  EXPECT_GT(reference_key(noon), 10 * reference_key(decoded(gen("sky-day"), r, 0)));
}

TEST(SequenceGenerators, TunnelExitSpans1e5InAFewFrames) {
  const auto k = keys(gen("tunnel-exit"), request(80, 45, 120));
  const double lo = *std::min_element(k.begin(), k.end()),
               hi = *std::max_element(k.begin(), k.end());
  EXPECT_LT(lo, 0.02);
  EXPECT_GT(hi, 500);
  EXPECT_GT(hi / lo, 1e5);
  int last_dark = -1, first_bright = -1;
  for (int i = 0; i < 60; ++i) {
    if (k[size_t(i)] < 0.05) last_dark = i;
    if (first_bright < 0 && k[size_t(i)] > 100) first_bright = i;
  }
  ASSERT_GE(last_dark, 0);
  ASSERT_GT(first_bright, last_dark);
  EXPECT_LE(first_bright - last_dark, 8) << "the exit should take a few frames";
  EXPECT_LT(k.back(), 0.05) << "and the sequence ends in the next tunnel";
}

TEST(SequenceGenerators, StrobeAlternatesKeysAbout100xApartAt10Hz) {
  const auto k = keys(gen("strobe"), request(64, 36, 30));
  for (int i = 0; i + 2 < 30; i += 3) {  // 10 Hz square wave at 30 fps: on, on, off
    EXPECT_NEAR(k[size_t(i)] / k[size_t(i + 1)], 1.0, 0.05);
    const double ratio = k[size_t(i)] / k[size_t(i + 2)];
    EXPECT_GT(ratio, 50) << i;
    EXPECT_LT(ratio, 200) << i;
  }
}

TEST(SequenceGenerators, NightCityHasLampsOf1e4AndLoneHotPixels) {
  const auto r = request(160, 90, 90);
  bool lone_glint = false;
  for (int i = 0; i < 12; ++i) {
    const FloatImage f = decoded(gen("night-city"), r, i);
    EXPECT_GT(max_luminance(f), 9e3);
    EXPECT_LT(reference_key(f), 0.2);
    for (int y = 1; y + 1 < f.height; ++y)
      for (int x = 1; x + 1 < f.width; ++x) {
        auto lum = [&](int xx, int yy) {
          const float* p = f.row(yy) + 3 * xx;
          return kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]);
        };
        if (lum(x, y) > 4e4 && lum(x - 1, y) < 1e3 && lum(x + 1, y) < 1e3 && lum(x, y - 1) < 1e3 &&
            lum(x, y + 1) < 1e3)
          lone_glint = true;
      }
  }
  EXPECT_TRUE(lone_glint);
}

TEST(SequenceGenerators, CutsEverySecondBetweenKeys1e3To1e6Apart) {
  const auto k = keys(gen("cuts"), request(64, 32, 150));
  for (int shot = 0; shot < 5; ++shot) {
    for (int i = shot * 30 + 1; i < shot * 30 + 30; ++i)
      EXPECT_NEAR(k[size_t(i)] / k[size_t(i - 1)], 1.0, 0.2)
          << "frame " << i << " is inside a shot";
    if (shot == 0) continue;
    const double jump = std::max(k[size_t(shot * 30)] / k[size_t(shot * 30 - 1)],
                                 k[size_t(shot * 30 - 1)] / k[size_t(shot * 30)]);
    EXPECT_GE(jump, 0.9e3) << "cut at frame " << shot * 30;
    EXPECT_LE(jump, 1.1e6) << "cut at frame " << shot * 30;
  }
}

TEST(SequenceGenerators, ExtremesHoldTheValuesTheyNameAsRgbeBytes) {
  const SequenceGenerator& g = gen("extremes");
  const GeneratorRequest r = request(64, 32, 16);
  RgbeImage f;
  auto count_if_pixel = [&](auto pred) {
    size_t n = 0;
    for (size_t i = 0; i < f.pixel_count(); ++i) n += pred(&f.bytes[4 * i]);
    return n;
  };
  g.render(r, 0, f);
  EXPECT_EQ(count_if_pixel([](const uint8_t* p) { return p[3] != 0; }), 0u);  // all black
  g.render(r, 2, f);
  EXPECT_EQ(count_if_pixel([](const uint8_t* p) { return p[0] == 255 && p[3] == 255; }),
            f.pixel_count());
  g.render(r, 3, f);
  EXPECT_EQ(count_if_pixel([](const uint8_t* p) { return p[3] != 0; }), 1u);  // one hot pixel
  g.render(r, 4, f);
  EXPECT_EQ(count_if_pixel(
                [](const uint8_t* p) { return p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] > 0; }),
            f.pixel_count());
  g.render(r, 12, f);
  EXPECT_EQ(count_if_pixel([](const uint8_t* p) { return p[3] >= 1 && p[3] <= 9; }),
            f.pixel_count());
  const FloatImage tiny = decoded(g, r, 1);
  EXPECT_NEAR(max_luminance(tiny), 1.5e-30, 0.3e-30);
  const FloatImage largest = decoded(g, r, 2);
  EXPECT_TRUE(std::isfinite(max_luminance(largest)));
  EXPECT_GT(max_luminance(largest), 1.6e38);
}

TEST(SequenceGenerators, SweepSpansSixteenStopsAndOrbitIsOneEquirectangularFrame) {
  const auto k = keys(gen("sweep"), request(64, 32, 24));
  const double span = *std::max_element(k.begin(), k.end()) / *std::min_element(k.begin(), k.end());
  EXPECT_NEAR(std::log2(span), 16.0, 0.3);
  const SequenceGenerator& orbit = gen("orbit");
  EXPECT_EQ(orbit.frames, 1);
  EXPECT_EQ(orbit.width, 2 * orbit.height);
  Scene s;
  orbit.configure(resolve_request(orbit, {}), s);
  EXPECT_EQ(s.view, ViewKind::envmap);
  EXPECT_EQ(s.envmap.object.reflectivity, 1.0);
}

TEST(SequenceGenerators, FromUsesTheGivenPicture) {
  FloatImage src;
  src.resize(32, 16);
  for (size_t i = 0; i < src.rgb.size(); ++i) src.rgb[i] = float(i % 7) + 0.5f;
  GeneratorRequest r = request(32, 16, 24);
  r.source = &src;
  const auto& sweep = gen("sweep");
  const FloatImage frame0 = decoded(sweep, r, 0);  // stops = 0 at frame 0
  EXPECT_NEAR(frame0.rgb[3], src.rgb[3], src.rgb[3] / 128);
}

}  // namespace
}  // namespace hdrcast
