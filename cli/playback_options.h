// What serve, render and soak share: the options that override a scene (docs/SPEC.md §3) and
// the kernel choice, and for render and soak the SCENE resolved into a scene and its frames.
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
  std::string scene;  // render and soak: the SCENE argument
  std::optional<double> fps;
  bool loop = false, no_loop = false;  // --loop, --no-loop: override the scene's
  bool follow = false;                 // --follow
  std::optional<std::string> size;
  // The live parameters given on the command line (--middle-grey ...), in the table's order
  // (scene/live_param_table.h), as written; each checked by the table when parsed.
  std::vector<std::optional<std::string>> live;
  std::string kernel = "auto";
  // --max-frame-pixels: the largest frame a pipeline takes (PipelineOptions::max_frame_pixels).
  std::optional<uint64_t> max_frame_pixels;
  // --frame-cache-mb: the frame cache's size (PipelineOptions::frame_cache_bytes); unset: the
  // command's default (serve's channels 128 MiB, render and soak none).
  std::optional<double> frame_cache_mb;
  size_t frame_cache_bytes(double default_mb) const {
    return size_t(frame_cache_mb.value_or(default_mb) * 1048576.0);
  }
};

// The overrides and --kernel (each command adds its own positional arguments).
void add_playback_options(CLI::App* cmd, PlaybackOptions& o);

struct Playback {
  Scene scene;
  std::vector<FrameRef> frames;
  KernelIsa isa;
};

// The overrides applied to `scene`; errors name the option.
Result<void> apply_overrides(const PlaybackOptions& o, Scene& scene);
Result<KernelIsa> resolve_kernel(const PlaybackOptions& o);
// Why resolve_kernel chose as it did, in a sentence: the option, the variable or the measurement.
std::string kernel_why(const PlaybackOptions& o);

// o.scene with the overrides applied, its frames and the kernel.
Result<Playback> resolve_playback(const PlaybackOptions& o);

// The sample library: sample_sequences/ of the source tree, or of the working directory.
std::string sample_library_path();

}  // namespace hdrcast
