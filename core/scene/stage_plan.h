// Which stages a scene's pipeline builds: only those the scene uses (docs/SPEC.md §6).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "scene/scene.h"

namespace hdrcast {

enum class Stage {
  decode,        // read and decode a frame, every frame
  decode_once,   // a single-frame source: decoded once, kept
  key,           // image key of every frame
  key_once,      // the key of a single frame, computed once
  adapt,         // temporal adaptation (by elapsed time)
  bloom,         // bright pass and blur
  tonemap,       // Reinhard on luminance (or the SDK's per-channel mirror)
  blue_shift,    // night tint under low adapted luminance
  cubemap,       // equirectangular environment to RGBE cube map, every frame
  cubemap_once,  // of a single environment frame, once
  shade,         // the environment-mapped object through the ps_2_0 mirror (tone maps per pixel)
  encode,        // JPEG
};
std::string_view to_string(Stage s);

struct StagePlan {
  std::vector<Stage> stages;
  bool has(Stage s) const;
  std::string describe() const;  // e.g. "decode -> key -> adapt -> tonemap -> encode"
};

// The stages for `scene` playing `frame_count` source frames.
StagePlan plan_stages(const Scene& scene, size_t frame_count);

// Whether the frames can stay RGBE bytes from decode to tone map, with no float frame: a
// direct view with no blue shift, bloom or robust metering (they need floats). A third of the
// memory traffic; an XYZE file is still converted to float.
bool frames_stay_rgbe(const Scene& scene);

}  // namespace hdrcast
