// What serve, render and soak share: the SCENE argument, the options that override the scene
// (docs/SPEC.md §3) and the kernel choice, resolved into a scene and its frame list.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/kernel_isa.h"
#include "scene/frame_sequence.h"
#include "scene/scene.h"

namespace hdrcast {

struct PlaybackOptions {
  std::string scene;  // empty: the default sample scene
  std::optional<double> fps, middle_grey, white, speed_up, speed_down;
  bool loop = false, no_loop = false;  // --loop, --no-loop: override the scene's
  std::optional<std::string> adapt, size;
  std::optional<int> quality;
  std::string kernel = "auto";
};

void add_playback_options(CLI::App* cmd, PlaybackOptions& o, bool scene_required);

struct Playback {
  Scene scene;
  std::vector<FrameRef> frames;
  KernelIsa isa;
};

// The scene with the overrides applied, its frames and the kernel; errors name the option.
Result<Playback> resolve_playback(const PlaybackOptions& o);

// The default scene: sample_sequences/default.json next to the executable's source tree, or
// in the working directory.
std::string default_scene_path();

}  // namespace hdrcast
