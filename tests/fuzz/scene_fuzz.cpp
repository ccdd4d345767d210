// libFuzzer target `scene`: the scene file parser on arbitrary text. It must either give a
// scene that survives a round trip through scene_to_json, or an error naming the source.
#include <cstdint>
#include <string>

#include "scene/scene.h"

using namespace hdrcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto scene = parse_scene(text, "fuzz.json", "/nonexistent");
  if (!scene) {
    if (scene.error().message.find("fuzz.json") == std::string::npos) __builtin_trap();
    return 0;
  }
  // What the parser accepted, written out and read back, is accepted again, unchanged.
  const std::string once = scene_to_json(*scene);
  auto again = parse_scene(once, "fuzz.json", "/nonexistent");
  if (!again || scene_to_json(*again) != once) __builtin_trap();
  return 0;
}
