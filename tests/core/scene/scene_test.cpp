// Scene files: defaults, every field, and an error naming file and field for each kind of bad
// input.
#include "scene/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/test_support.h"

namespace hdrcast {
namespace {

Result<Scene> parse(const std::string& json) {
  return parse_scene(json, "s.json", "/base");
}

TEST(Scene, EmptyObjectGivesEveryDefault) {
  auto s = parse("{}");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->frames, "%04d.hdr");
  EXPECT_EQ(s->name, "base");
  EXPECT_EQ(s->fps, 30.0);
  EXPECT_TRUE(s->loop);
  EXPECT_EQ(s->view, ViewKind::direct);
  EXPECT_EQ(s->key.delta, 1e-4);
  EXPECT_EQ(s->adaptation.mode, AdaptMode::exp);
  EXPECT_EQ(s->tonemap.middle_grey, 0.18);
  EXPECT_EQ(s->quality, 85);
  EXPECT_FALSE(s->bloom.has_value());
  EXPECT_FALSE(s->blue_shift);
}

TEST(Scene, ReadsTheSpecExampleAndEnvmapFields) {
  auto s = parse(R"({ "name": "tunnel-exit", "frames": "frames/%04d.hdr", "fps": 30, "loop": true,
    "view": "direct", "key": {"delta": 1e-4, "subsample": 1},
    "adaptation": {"mode": "exp", "speed_up": 3.0, "speed_down": 1.0},
    "tonemap": {"middle_grey": 0.18, "white": 4.0}, "encode": {"quality": 85} })");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->name, "tunnel-exit");
  EXPECT_EQ(s->adaptation.speed_up, 3.0);
  EXPECT_EQ(s->tonemap.white, 4.0);
  auto e = parse(R"({"view": "envmap", "size": [640, 360], "camera": {"distance": 5, "fov_deg": 45},
    "object": {"shape": "torus", "color": [1, 0.5, 0], "reflectivity": 0.7},
    "environment": {"face_size": 128, "mode": "exact", "background": false},
    "bloom": {"threshold": 2}, "blue_shift": true})");
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_EQ(e->envmap.width, 640);
  EXPECT_EQ(e->envmap.height, 360);
  EXPECT_EQ(e->envmap.camera.distance, 5);
  EXPECT_EQ(e->envmap.object.shape, ShapeKind::torus);
  EXPECT_EQ(e->envmap.object.color[1], 0.5);
  EXPECT_EQ(e->envmap.mode, EnvmapMode::exact);
  EXPECT_FALSE(e->envmap.background);
  ASSERT_TRUE(e->bloom.has_value());
  EXPECT_EQ(e->bloom->threshold, 2);
  EXPECT_EQ(e->bloom->offset, 10.0);  // the SDK's default kept
  auto size = parse(R"({"view": "envmap", "size": "1920x1080"})");
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(size->envmap.width, 1920);
}

// Found by the scene fuzzer's seed: nlohmann-json throws out_of_range, not parse_error, for a
// number beyond double's range; it must be an error, not an escaped exception.
TEST(Scene, NumberBeyondDoubleIsAnErrorNotAnException) {
  auto s = parse(R"({"fps": 1e400})");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("s.json"), std::string::npos) << s.error().message;
}

TEST(Scene, SrgbCurveIsExactUnlessTheSceneAsksForTheSeries) {
  auto d = parse("{}");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->tonemap.srgb, SrgbQuality::exact);
  auto f = parse(R"({"tonemap": {"srgb": "fast"}})");
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->tonemap.srgb, SrgbQuality::fast);
  auto bad = parse(R"({"tonemap": {"srgb": "approximate"}})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("srgb"), std::string::npos) << bad.error().message;
}

TEST(Scene, AsymModeDefaultsToFasterBrightening) {
  auto s = parse(R"({"adaptation": {"mode": "asym"}})");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->adaptation.speed_up, 3.0);
  EXPECT_EQ(s->adaptation.speed_down, 1.0);
}

TEST(Scene, SerialisedSceneParsesBackToTheSame) {
  auto s =
      parse(R"({"view": "envmap", "name": "x", "bloom": {}, "adaptation": {"mode": "clamp"}})");
  ASSERT_TRUE(s.ok());
  auto again = parse_scene(scene_to_json(*s), "again.json", "/base");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(scene_to_json(*again), scene_to_json(*s));
}

struct BadScene {
  const char* name;
  const char* json;
  const char* phrase;
};
void PrintTo(const BadScene& b, std::ostream* os) {
  *os << b.name;
}

class SceneErrors : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneErrors, NameTheFileAndTheField) {
  auto s = parse(GetParam().json);
  ASSERT_FALSE(s.ok()) << GetParam().name;
  EXPECT_EQ(s.error().code, ErrorCode::format);
  EXPECT_EQ(s.error().message.rfind("s.json: ", 0), 0u) << s.error().message;
  EXPECT_NE(s.error().message.find(GetParam().phrase), std::string::npos) << s.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneErrors,
    ::testing::Values(
        BadScene{"not_json", "{\"fps\": 30,", "not valid JSON"},
        BadScene{"not_object", "[1, 2]", "expected an object"},
        BadScene{"unknown_top", R"({"fsp": 30})", "unknown field 'fsp'"},
        BadScene{"unknown_nested", R"({"adaptation": {"sped_up": 3}})",
                 "unknown field 'adaptation.sped_up'"},
        BadScene{"wrong_type_number", R"({"fps": "fast"})", "field 'fps': expected a number"},
        BadScene{"wrong_type_bool", R"({"loop": 1})", "field 'loop': expected true or false"},
        BadScene{"wrong_type_object", R"({"tonemap": 0.18})",
                 "field 'tonemap': expected an object"},
        BadScene{"wrong_type_string", R"({"frames": 7})",
                 "field 'frames': expected a non-empty string"},
        BadScene{"empty_string", R"({"name": ""})", "field 'name'"},
        BadScene{"fps_zero", R"({"fps": 0})", "field 'fps': expected a number in (0, 1000]"},
        BadScene{"fps_huge", R"({"fps": 1e9})", "field 'fps'"},
        BadScene{"negative_grey", R"({"tonemap": {"middle_grey": -1}})",
                 "field 'tonemap.middle_grey'"},
        BadScene{"quality_range", R"({"encode": {"quality": 101}})",
                 "field 'encode.quality': expected a whole number in [1, 100]"},
        BadScene{"quality_fraction", R"({"encode": {"quality": 85.5}})", "field 'encode.quality'"},
        BadScene{"bad_mode", R"({"adaptation": {"mode": "fast"}})",
                 "expected one of none, clamp, exp, asym"},
        BadScene{"bad_view", R"({"view": "panorama"})",
                 "field 'view': expected one of direct, envmap"},
        BadScene{"subsample_zero", R"({"key": {"subsample": 0}})", "field 'key.subsample'"},
        BadScene{"delta_zero", R"({"key": {"delta": 0}})", "field 'key.delta'"},
        BadScene{"bad_size", R"({"view": "envmap", "size": "big"})",
                 "field 'size': expected \"WxH\""},
        BadScene{"tiny_size", R"({"view": "envmap", "size": [2, 2]})", "field 'size'"},
        BadScene{"bad_color", R"({"view": "envmap", "object": {"color": [1, 2]}})",
                 "field 'object.color'"},
        BadScene{"negative_color", R"({"view": "envmap", "object": {"color": [1, -2, 0]}})",
                 "field 'object.color'"},
        BadScene{"envmap_field_in_direct", R"({"camera": {"distance": 4}})",
                 "field 'camera' is only for"},
        BadScene{"camera_inside", R"({"view": "envmap", "camera": {"distance": 0.5}})",
                 "inside the object"},
        BadScene{"bloom_not_object", R"({"bloom": true})", "field 'bloom': expected an object"},
        BadScene{"unknown_in_bloom", R"({"bloom": {"radius": 3}})",
                 "unknown field 'bloom.radius'"}));

TEST(SceneLoad, TakesAFileAFolderFramesAPatternOrOneHdr) {
  namespace fs = std::filesystem;
  const fs::path dir = test::temp_path("scene-load");
  fs::create_directories(dir / "frames");
  std::ofstream(dir / "scene.json") << R"({"name": "here", "frames": "frames/%04d.hdr"})";
  std::ofstream(dir / "frames" / "0001.hdr") << "x";
  auto by_file = load_scene((dir / "scene.json").string());
  ASSERT_TRUE(by_file.ok()) << by_file.error().message;
  EXPECT_EQ(by_file->name, "here");
  EXPECT_EQ(by_file->base_dir, dir.string());
  auto by_folder = load_scene(dir.string());
  ASSERT_TRUE(by_folder.ok());
  EXPECT_EQ(by_folder->name, "here");
  auto frames_folder = load_scene((dir / "frames").string());
  ASSERT_TRUE(frames_folder.ok());
  EXPECT_EQ(frames_folder->frames, (dir / "frames").string());
  auto pattern = load_scene((dir / "frames" / "%04d.hdr").string());
  ASSERT_TRUE(pattern.ok());
  auto one = load_scene((dir / "frames" / "0001.hdr").string());
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->name, "0001");
  EXPECT_EQ(load_scene((dir / "nope").string()).error().code, ErrorCode::io);
  fs::create_directories(dir / "empty");
  EXPECT_EQ(load_scene((dir / "empty").string()).error().code, ErrorCode::usage);
  std::ofstream(dir / "bad.json") << R"({"fps": -3})";
  auto bad = load_scene((dir / "bad.json").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bad.json"), std::string::npos);
}

}  // namespace
}  // namespace hdrcast
