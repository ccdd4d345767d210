// The named scenes of a list of sources: each source a scene (file, sequence folder, .hdr file,
// printf pattern) or a library folder whose scene files and sequence folders are scenes of their
// own, each named by its scene name, unique and safe in a URL. `serve` makes a channel of each
// (docs/SPEC.md §4.1).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "scene/scene.h"

namespace hdrcast {

struct LibraryScene {
  std::string name;  // the scene's name made safe for a URL; unique in the library
  Scene scene;
  size_t frame_count = 0;     // frames found when the library was read
  int width = 0, height = 0;  // output size; 0 when no frame could be read
};

struct SceneLibrary {
  std::vector<LibraryScene> scenes;  // in the order of the sources, each folder by path
  // Scene files and folders of a library folder that were left out, each with the reason.
  std::vector<std::string> skipped;
};

// A name for a URL path segment: letters, digits, '.', '_' and '-' kept, any other run of
// characters becomes one '-'; never empty, never "." or "..".
std::string url_safe_name(std::string_view scene_name);

// Whether `path` is a library folder: a folder with neither scene.json nor .hdr frames of its
// own (a sequence folder or a scene folder is one scene).
bool is_library_folder(const std::string& path);

// Reads every source. A source that is not a library folder is one scene and any error in it
// is an error; in a library folder a scene file that does not parse or plays no frame is
// skipped and listed. Folders that a scene file plays are its frames, not scenes of their
// own (even when they hold a scene.json). Two scenes with one name are an error that names
// both sources.
// `adjust`, if given, changes each scene before its frames are listed (the command line's
// overrides); its error stops the load.
using SceneAdjustment = std::function<Result<void>(Scene&)>;
// A library folder's symbolic links are followed once each (a loop is walked no further) and,
// unless `links_out`, only to what lies inside the folder: a link out of it (to / say) is
// skipped and says so in `skipped`.
Result<SceneLibrary> load_scene_library(const std::vector<std::string>& sources,
                                        const SceneAdjustment& adjust = {}, bool links_out = false);

}  // namespace hdrcast
