// The exposure controller: key, adaptation and exposure for one frame.
#include "exposure/exposure_controller.h"

#include "tonemap/tone_mapper.h"

namespace hdrcast {

template <class MeasureKey>
FrameExposure ExposureController::step(double dt, const Scene& scene, bool key_changed,
                                       MeasureKey measure) {
  FrameExposure f;
  const AdaptationParams params = AdaptationParams::from_scene(scene);
  if (scene.adaptation.mode != AdaptMode::none || key_always_) {
    if (key_changed || last_key_ <= 0) {
      KeyOptions o;
      o.delta = scene.key.delta;
      o.subsample = scene.key.subsample;
      o.ignore_dark = scene.key.ignore_dark;
      o.ignore_bright = scene.key.ignore_bright;
      last_key_ = measure(o);
    }
    f.key = last_key_;
  }
  const AdaptationStep step = adaptation_.advance(f.key > 0 ? f.key : params.fixed_key, dt, params);
  f.target = step.target;
  f.adapted = step.adapted;
  f.cut = step.cut;
  f.rejected = step.rejected;
  f.exposure = exposure_for(scene.tonemap, step.adapted);
  return f;
}

FrameExposure ExposureController::advance(const FloatImage& frame, double dt, const Scene& scene,
                                          bool key_changed, RowRunner* rows) {
  return step(dt, scene, key_changed,
              [&](const KeyOptions& o) { return meter_.measure(frame, o, rows); });
}

FrameExposure ExposureController::advance(const RgbeImage& frame, const RgbeToFloatParams& decode,
                                          double dt, const Scene& scene, bool key_changed,
                                          RowRunner* rows) {
  return step(dt, scene, key_changed,
              [&](const KeyOptions& o) { return meter_.measure(frame, decode, o, rows); });
}

FrameExposure ExposureController::advance(double known_key, double dt, const Scene& scene,
                                          bool key_changed) {
  return step(dt, scene, key_changed, [&](const KeyOptions&) { return known_key; });
}

}  // namespace hdrcast
