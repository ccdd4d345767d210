// The map stage (thread hdrcast-map): takes each decoded frame when it is due, or holds the
// one on screen (paused, ended, one-frame source), and maps it into a free mapped slot: key
// and adaptation, cube map and shader for envmap scenes, effects, tone map to YUV 4:2:0.
#pragma once

#include <memory>

#include "envmap/cube_map.h"
#include "envmap/renderer.h"
#include "exposure/exposure_controller.h"
#include "pipeline/pipeline_state.h"
#include "pipeline/row_team.h"
#include "stability/stability_meter.h"
#include "tonemap/effects.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {

class MapStage {
 public:
  // Built on the map thread: its row helpers start with it.
  explicit MapStage(PipelineState& state);
  void run();  // until the stop, max_frames, or the end of an unpaced run

 private:
  // One output frame from `in` (`fresh`: first time shown, so its key and cube are new).
  void map_frame(DecodedSlot& in, bool fresh, double dt, int64_t out_index, MappedSlot& out);
  // The stability meter on (always with PipelineOptions::stability, else while a page asks).
  void start_stability();
  void update_stability(Clock::time_point now);

  PipelineState& s_;
  ExposureController controller_;
  ToneMapper mapper_;
  CubeMapBuilder cube_builder_;
  CubeMap cube_;
  const EnvmapRenderer renderer_;
  Bloom bloom_;
  FloatImage work_;
  // Shares the map stage's rows with the decode core (when there are two cores): what the
  // decode and encode threads leave idle there goes to this frame's key, shading and tone map.
  std::unique_ptr<RowTeam> team_;
  // The scene with this frame's live parameters: a copy kept by the map thread, so a frame
  // assigns numbers only and allocates nothing.
  Scene frame_scene_;
  std::unique_ptr<StabilityMeter> stability_;  // with PipelineOptions::stability
};

}  // namespace hdrcast
