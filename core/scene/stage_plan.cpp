// The rules that leave out what a scene does not need.
#include "scene/stage_plan.h"

#include <algorithm>

namespace hdrcast {

std::string_view to_string(Stage s) {
  switch (s) {
    case Stage::decode:
      return "decode";
    case Stage::decode_once:
      return "decode_once";
    case Stage::key:
      return "key";
    case Stage::key_once:
      return "key_once";
    case Stage::adapt:
      return "adapt";
    case Stage::bloom:
      return "bloom";
    case Stage::tonemap:
      return "tonemap";
    case Stage::blue_shift:
      return "blue_shift";
    case Stage::cubemap:
      return "cubemap";
    case Stage::cubemap_once:
      return "cubemap_once";
    case Stage::shade:
      return "shade";
    case Stage::encode:
      return "encode";
  }
  return "?";
}

bool StagePlan::has(Stage s) const {
  return std::find(stages.begin(), stages.end(), s) != stages.end();
}

std::string StagePlan::describe() const {
  std::string out;
  for (Stage s : stages) out += (out.empty() ? "" : " -> ") + std::string(to_string(s));
  return out;
}

StagePlan plan_stages(const Scene& scene, size_t frame_count) {
  StagePlan p;
  const bool single = frame_count == 1 && !scene.follow;  // a followed folder grows
  const bool fixed_exposure = scene.adaptation.mode == AdaptMode::none;
  p.stages.push_back(single ? Stage::decode_once : Stage::decode);
  if (!fixed_exposure) {
    p.stages.push_back(single ? Stage::key_once : Stage::key);
    p.stages.push_back(Stage::adapt);  // even on one frame: a first frame settles over time
  }
  if (scene.view == ViewKind::envmap) {
    p.stages.push_back(single ? Stage::cubemap_once : Stage::cubemap);
    p.stages.push_back(Stage::shade);
  } else {
    // The SDK's order: blue shift on the scene, the bright pass of bloom on the scene, the tone
    // map, then the bloom added to the mapped values (inside the tonemap stage).
    if (scene.blue_shift) p.stages.push_back(Stage::blue_shift);
    if (scene.bloom) p.stages.push_back(Stage::bloom);
    p.stages.push_back(Stage::tonemap);
  }
  p.stages.push_back(Stage::encode);
  return p;
}

bool frames_stay_rgbe(const Scene& scene) {
  return scene.view == ViewKind::direct && !scene.blue_shift && !scene.bloom &&
         scene.key.ignore_dark <= 0 && scene.key.ignore_bright <= 0;
}

}  // namespace hdrcast
