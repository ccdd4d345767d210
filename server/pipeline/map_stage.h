// The map stage (thread hdrcast-map): takes each decoded frame when it is due, or holds the
// one on screen (paused, ended, one-frame source), and maps it into a free mapped slot: key
// and adaptation, cube map and shader for envmap scenes, effects, tone map to YUV 4:2:0.
#pragma once

#include <cmath>
#include <memory>
#include <optional>

#include "envmap/cube_map.h"
#include "envmap/renderer.h"
#include "exposure/exposure_controller.h"
#include "pipeline/decode_stage.h"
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
  // What decides a held frame's bytes, besides the frame itself: the same twice, and no new
  // client since, means the frame need not be mapped or encoded again.
  struct OutputInputs {
    const DecodedSlot* frame = nullptr;  // the picture
    uint64_t generation = 0;
    FrameCacheKey bytes;  // the frame cache's key: the source, the curve, effects, quality
    bool operator==(const OutputInputs&) const = default;
  };
  // One frame's work in progress, from step to step.
  struct FrameWork {
    Clock::time_point start, tone_start;
    double t = 0;            // the trace's time of this frame
    bool from_rgbe = false;  // tone mapped from the RGBE bytes
    bool gain_map = false;
    FrameExposure exposure;
    ToneKernelParams tone;
    double key_ms = 0, render_ms = 0, tonemap_ms = 0;
  };

  // One output frame from `in` (`fresh`: first time shown, so its key and cube are new). False
  // when `held` and its output would be the last one again, which every client has: the
  // adaptation advanced, nothing else was done, and `out` was not written. Its steps follow.
  bool map_frame(DecodedSlot& in, bool fresh, bool held, double dt, int64_t out_index,
                 MappedSlot& out);
  // The live parameters, the trace row's header, whether a gain map is made.
  FrameWork begin_frame(const DecodedSlot& in, bool fresh, int64_t out_index, MappedSlot& out);
  // The key (when fresh; `kept_key` for a frame left undecoded, none under a fixed exposure),
  // the adaptation over dt, the curve's parameters.
  void adapt(DecodedSlot& in, bool fresh, double dt, std::optional<double> kept_key, FrameWork& f);
  // Everything that decides the bytes of `in`'s output under f's exposure and curve.
  FrameCacheKey output_key(const DecodedSlot& in, const FrameWork& f) const;
  // A held frame whose output would be the last one again (remembers these inputs).
  bool output_unchanged(const DecodedSlot& in, bool fresh, bool held, const FrameWork& f);
  // A frame the decoder left to the cache, decoded now that its pixels are needed after all;
  // false if it cannot be read (the failure counted).
  bool decoded_now(DecodedSlot& in, FrameWork& f);
  // The frame's JPEG from the frame cache when it holds one made under the same inputs (true:
  // `out` carries it and its row's figures); else the key the encoder keeps it under.
  bool from_cache(const DecodedSlot& in, const FrameWork& f, MappedSlot& out);
  // What is tone mapped: the shaded environment, the frame with its effects, or the frame.
  const FloatImage& make_picture(DecodedSlot& in, bool fresh, FrameWork& f);
  void tone_map(const DecodedSlot& in, const FloatImage& picture, FrameWork& f, MappedSlot& out);
  void make_frame_gain_map(const DecodedSlot& in, const FloatImage& picture, const FrameWork& f,
                           MappedSlot& out);
  void measure_stability(const DecodedSlot& in, const FloatImage& picture, bool fresh,
                         const FrameWork& f, MappedSlot& out);
  // The stability measures' input series: the frame's mean of log2(L + delta) over every
  // pixel. The key itself when it is exact; else (subsampled or robust metering) measured
  // here exactly, once a frame, so the estimator's errors count as the flicker they cause.
  double input_log2_mean(const DecodedSlot& in, bool fresh, const FrameWork& f);
  // The trace row's figures and the map stage's status.
  void finish_row(const DecodedSlot& in, bool fresh, const FrameWork& f, MappedSlot& out);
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
  KeyMeter exact_key_;                         // the input series' when the key is estimated
  double exact_log2_mean_ = NAN;               // of the frame last measured so
  bool late_decode_failed_ = false;            // the last map_frame's frame could not be read
  DecodeStage late_decoder_;  // for a frame the decoder left to the cache, when it is needed
  OutputInputs last_inputs_;  // of the last frame mapped
  int64_t last_demand_ = -1;  // PipelineState::demand() when it was mapped
};

}  // namespace hdrcast
