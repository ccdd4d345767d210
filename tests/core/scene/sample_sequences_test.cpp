// The committed sample scenes: they parse, agree with their generators, and plan the right stages.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "generate/sequence_generator.h"
#include "rgbe/decoder.h"
#include "scene/frame_sequence.h"
#include "scene/scene.h"
#include "scene/stage_plan.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

std::string samples_dir() {
  return test::data_dir() + "/../../sample_sequences";
}

// The generator behind each committed scene, and the stages it must plan.
struct Expectation {
  const char* generator;
  const char* stages;
};
const std::map<std::string, Expectation>& expectations() {
  static const char* kDirect = "decode -> key -> adapt -> tonemap -> encode";
  static const char* kOrbit = "decode_once -> key_once -> adapt -> cubemap_once -> shade -> encode";
  static const std::map<std::string, Expectation> e = {
      {"sky-day", {"sky-day", kDirect}},
      {"tunnel-exit", {"tunnel-exit", kDirect}},
      {"strobe", {"strobe", kDirect}},
      {"night-city",
       {"night-city", "decode -> key -> adapt -> blue_shift -> bloom -> tonemap -> encode"}},
      {"cuts", {"cuts", kDirect}},
      {"extremes", {"extremes", kDirect}},
      {"orbit", {"orbit", kOrbit}},
      {"sweep", {"sweep", kDirect}},
      {"forest-orbit", {"orbit", kOrbit}},
      {"forest-sweep", {"sweep", kDirect}},
  };
  return e;
}

bool samples_required() {
  return std::getenv("HDRCAST_REQUIRE_SAMPLES") != nullptr;
}

TEST(SampleSequences, EverySceneFileParsesAgreesWithItsGeneratorAndPlansItsStages) {
  int seen = 0;
  for (const auto& entry : fs::directory_iterator(samples_dir())) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();
    SCOPED_TRACE(stem);
    ASSERT_TRUE(expectations().count(stem)) << "a sample scene without expectations: " << stem;
    const Expectation& want = expectations().at(stem);
    auto scene = load_scene(entry.path().string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ++seen;
    const SequenceGenerator* g = find_sequence_generator(want.generator);
    ASSERT_NE(g, nullptr);
    Scene made;
    g->configure(resolve_request(*g, {}), made);
    EXPECT_EQ(scene->view, made.view);
    EXPECT_EQ(scene->adaptation.mode, made.adaptation.mode);
    EXPECT_EQ(scene->adaptation.speed_up, made.adaptation.speed_up);
    EXPECT_EQ(scene->adaptation.speed_down, made.adaptation.speed_down);
    EXPECT_EQ(scene->adaptation.cut_detection, made.adaptation.cut_detection);
    EXPECT_EQ(scene->key.ignore_bright, made.key.ignore_bright);
    EXPECT_EQ(scene->bloom.has_value(), made.bloom.has_value());
    EXPECT_EQ(scene->blue_shift, made.blue_shift);
    EXPECT_EQ(scene->envmap.object.reflectivity, made.envmap.object.reflectivity);
    size_t frame_count = size_t(g->frames);
    auto frames = resolve_frames(*scene);
    if (frames.ok()) {
      frame_count = frames->size();
      RgbeDecoder decoder(rgbe_kernels(best_kernel_isa()));
      FloatImage first;
      auto h = decoder.decode_file(frames->front().path, first);
      EXPECT_TRUE(h.ok()) << h.error().message;
    } else if (samples_required() || stem == "extremes") {
      ADD_FAILURE() << "frames missing: " << frames.error().message;
    }
    EXPECT_EQ(plan_stages(*scene, frame_count).describe(), want.stages);
  }
  EXPECT_EQ(seen, int(expectations().size()));
}

TEST(SampleSequences, CommittedExtremesFramesAreWhatTheGeneratorWrites) {
  const SequenceGenerator* g = find_sequence_generator("extremes");
  ASSERT_NE(g, nullptr);
  const GeneratorRequest r = resolve_request(*g, {});
  RgbeDecoder decoder(rgbe_kernels(best_kernel_isa()));
  for (int i = 0; i < r.frames; ++i) {
    RgbeImage expected, committed;
    g->render(r, i, expected);
    char name[32];
    std::snprintf(name, sizeof name, "/extremes/%04d.hdr", i);
    auto h = decoder.decode_file(samples_dir() + name, committed);
    ASSERT_TRUE(h.ok()) << h.error().message;
    EXPECT_EQ(committed.bytes, expected.bytes) << name;
  }
}

}  // namespace
}  // namespace hdrcast
