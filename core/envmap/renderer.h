// Frames of an envmap scene: the orbiting camera's uniforms and a whole frame through the
// envmap kernels, as linear RGB for the tone mapper (mirror mode: its per-channel operator).
#pragma once

#include <vector>

#include "base/image.h"
#include "base/row_runner.h"
#include "envmap/cube_map.h"
#include "envmap/kernels.h"
#include "scene/scene.h"

namespace hdrcast {

class EnvmapRenderer {
 public:
  EnvmapRenderer(const EnvmapSettings& settings, const EnvmapKernels& kernels)
      : settings_(settings), kernels_(kernels) {}
  // The frame at time t (seconds since the start) into `out` (resized to the scene's size).
  // `rows`, when given, shares the rows among its workers (the same image).
  void render(const CubeMap& cube, double t, FloatImage& out, RowRunner* rows = nullptr) const;
  const EnvmapSettings& settings() const { return settings_; }

 private:
  EnvmapSettings settings_;
  const EnvmapKernels& kernels_;
};

// The same frame through the double reference, 3 doubles a pixel.
void render_envmap_reference(const EnvmapSettings& settings, const CubeMap& cube, double t,
                             std::vector<double>& out);

// The tone settings an envmap scene is mapped with: mirror mode uses the SDK's per-channel
// operator and raw output, exact mode the scene's own.
ToneSettings envmap_tone_settings(const Scene& scene);

}  // namespace hdrcast
