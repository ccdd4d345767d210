// Per frame: the key (unless the exposure is fixed), the adaptation by elapsed time, and the
// exposure the tone map applies; the values the trace records.
#pragma once

#include "exposure/adaptation.h"
#include "key/key_meter.h"
#include "scene/scene.h"

namespace hdrcast {

struct FrameExposure {
  double key = 0;       // log-average luminance of the frame (0 when not computed)
  double target = 0;    // what adaptation aims at
  double adapted = 0;   // the damped value
  double exposure = 0;  // middle_grey / adapted * 2^bias (the SDK's form in mirror mode)
  bool cut = false;
  bool rejected = false;  // the key was not finite and positive
};

class ExposureController {
 public:
  explicit ExposureController(const KeyKernels& kernels) : meter_(kernels) {}
  // `scene` carries the live parameters of this frame. `key_changed` is false when the
  // frame is the same as last time (a one-frame environment): the key is not measured again.
  // `rows`, when given, shares the key's rows among its workers.
  FrameExposure advance(const FloatImage& frame, double dt, const Scene& scene,
                        bool key_changed = true, RowRunner* rows = nullptr);
  // The same with the key straight from RGBE bytes (plain exact mean: robust metering and
  // sdk64 need the float frame).
  FrameExposure advance(const RgbeImage& frame, const RgbeToFloatParams& decode, double dt,
                        const Scene& scene, bool key_changed = true, RowRunner* rows = nullptr);
  // The same with the frame's key known (measured before, under the scene's key settings):
  // nothing is measured.
  FrameExposure advance(double known_key, double dt, const Scene& scene, bool key_changed = true);
  // Measure the key in every mode, `none` included (where the exposure does not use it), for
  // the stability measures, whose input series it is.
  void measure_key_always(bool on) { key_always_ = on; }
  void reset() {
    adaptation_.reset();
    last_key_ = 0;
  }

 private:
  template <class MeasureKey>
  FrameExposure step(double dt, const Scene& scene, bool key_changed, MeasureKey measure);
  KeyMeter meter_;
  Adaptation adaptation_;
  double last_key_ = 0;
  bool key_always_ = false;
};

}  // namespace hdrcast
