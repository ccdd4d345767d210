// Channel libraries on folders made here: names made safe for URLs, a library folder's scene
// files and sequence folders as channels (folders a scene plays are not channels of their
// own), broken scenes skipped with the reason, a clash naming both sources, and the committed
// sample library without a clash.
#include "scene/scene_library.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

void write_sequence(const fs::path& dir, int w, int h, int count = 2) {
  ASSERT_TRUE(test::write_random_sequence(dir.string(), w, h, count));
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::vector<std::string> names_of(const SceneLibrary& library) {
  std::vector<std::string> out;
  for (const auto& c : library.scenes) out.push_back(c.name);
  return out;
}

TEST(SceneLibrary, NamesAreSafeInAUrlPath) {
  EXPECT_EQ(url_safe_name("sky-day"), "sky-day");
  EXPECT_EQ(url_safe_name("Night City 2"), "Night-City-2");
  EXPECT_EQ(url_safe_name("a/../b"), "a-..-b");
  EXPECT_EQ(url_safe_name(".."), "channel");
  EXPECT_EQ(url_safe_name(""), "channel");
  EXPECT_EQ(url_safe_name(".hidden"), "-hidden");
  EXPECT_EQ(url_safe_name("%2e%2e"), "-2e-2e");
  EXPECT_EQ(url_safe_name(std::string(200, 'x')).size(), 64u);
}

TEST(SceneLibrary, AFolderOfScenesAndSequencesIsALibrary) {
  const fs::path lib = test::temp_path("library");
  write_sequence(lib / "beach", 16, 8);
  write_sequence(lib / "deep/deeper/cave", 12, 6, 3);
  write_sequence(lib / "frames-of-dusk", 20, 10);
  write_text(lib / "scenes/dusk.json",
             R"({"name": "dusk", "frames": "../frames-of-dusk/%04d.hdr", "fps": 12})");
  write_text(lib / "scenes/broken.json", R"({"name": "broken", "fps": "fast"})");
  write_text(lib / ".hidden/x.json", R"({"name": "x"})");
  EXPECT_TRUE(is_library_folder(lib.string()));
  EXPECT_FALSE(is_library_folder((lib / "beach").string()));

  auto library = load_scene_library({lib.string()});
  ASSERT_TRUE(library.ok()) << library.error().message;
  // Scene files first, then sequence folders, each by path; frames-of-dusk is dusk's.
  EXPECT_EQ(names_of(*library), (std::vector<std::string>{"dusk", "beach", "cave"}));
  const LibraryScene& dusk = library->scenes[0];
  EXPECT_EQ(dusk.frame_count, 2u);
  EXPECT_EQ(dusk.width, 20);
  EXPECT_EQ(dusk.height, 10);
  EXPECT_EQ(dusk.scene.fps, 12);
  EXPECT_EQ(library->scenes[2].frame_count, 3u);
  ASSERT_EQ(library->skipped.size(), 1u);
  EXPECT_NE(library->skipped[0].find("broken.json"), std::string::npos) << library->skipped[0];
}

TEST(SceneLibrary, SourcesMixAndAClashNamesBothFiles) {
  const fs::path root = test::temp_path("clash");
  write_sequence(root / "a/sky", 8, 8);
  write_sequence(root / "b/sky", 8, 8);
  write_sequence(root / "c", 8, 4);
  auto mixed = load_scene_library({(root / "a").string(), (root / "c").string()});
  ASSERT_TRUE(mixed.ok()) << mixed.error().message;
  EXPECT_EQ(names_of(*mixed), (std::vector<std::string>{"sky", "c"}));

  auto clash = load_scene_library({(root / "a").string(), (root / "b").string()});
  ASSERT_FALSE(clash.ok());
  EXPECT_NE(clash.error().message.find("'sky'"), std::string::npos) << clash.error().message;
  EXPECT_NE(clash.error().message.find((root / "a/sky").string()), std::string::npos);
  EXPECT_NE(clash.error().message.find((root / "b/sky").string()), std::string::npos);
}

TEST(SceneLibrary, AScenePlayingNothingIsAnErrorAloneAndSkippedInALibrary) {
  const fs::path root = test::temp_path("empty-scene");
  write_text(root / "lib/gone.json", R"({"name": "gone", "frames": "nowhere/%04d.hdr"})");
  write_sequence(root / "lib/here", 8, 8);
  auto alone = load_scene_library({(root / "lib/gone.json").string()});
  EXPECT_FALSE(alone.ok());
  auto library = load_scene_library({(root / "lib").string()});
  ASSERT_TRUE(library.ok()) << library.error().message;
  EXPECT_EQ(names_of(*library), std::vector<std::string>{"here"});
  EXPECT_EQ(library->skipped.size(), 1u);
  auto empty = load_scene_library({(root / "lib/nowhere").string()});
  EXPECT_FALSE(empty.ok());
}

// Links: a loop is walked once (no false clash), a second way to a folder adds nothing, and a
// link out of the library (to / say) is skipped and said so, unless links out are asked for.
TEST(SceneLibrary, LinksAreFollowedOnceAndNeverOutOfTheLibraryUnlessAsked) {
  const fs::path root = test::temp_path("links");
  write_sequence(root / "lib/shots/a", 8, 8);
  write_sequence(root / "outside/b", 8, 8);
  fs::create_directory_symlink(root / "lib", root / "lib/shots/loop");  // lib/shots/loop -> lib
  fs::create_directory_symlink(root / "lib/shots/a", root / "lib/again");
  fs::create_directory_symlink("/", root / "lib/everything");
  fs::create_directory_symlink(root / "outside/b", root / "lib/b");
  auto library = load_scene_library({(root / "lib").string()});
  ASSERT_TRUE(library.ok()) << library.error().message;
  EXPECT_EQ(names_of(*library), std::vector<std::string>{"a"});
  int out_links = 0;
  for (const std::string& why : library->skipped)
    out_links += why.find("a link out of the library folder") != std::string::npos;
  EXPECT_EQ(out_links, 2) << "everything and b";
  fs::remove(root / "lib/everything");  // followed, it would walk the whole file system
  auto with_out = load_scene_library({(root / "lib").string()}, {}, true);
  ASSERT_TRUE(with_out.ok()) << with_out.error().message;
  std::vector<std::string> names = names_of(*with_out);
  EXPECT_NE(std::find(names.begin(), names.end(), "b"), names.end());
}

TEST(SceneLibrary, TheSampleLibraryHasNoClashAndNoFolderOfItsScenesAsAChannel) {
  auto library = load_scene_library({test::data_dir() + "/../../sample_sequences"});
  ASSERT_TRUE(library.ok()) << library.error().message;
  std::set<std::string> names;
  for (const auto& c : library->scenes) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_NE(c.scene.source.find(".json"), std::string::npos)
        << c.name << " comes from " << c.scene.source << ", not from a scene file";
  }
  EXPECT_TRUE(names.count("extremes"));  // its frames are committed
}

}  // namespace
}  // namespace hdrcast
