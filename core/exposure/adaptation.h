// Temporal adaptation of the exposure, as an eye adapts: a function of elapsed time, exact for
// any time step, with no overshoot, and no nonfinite value ever entering its state.
#pragma once

#include "scene/scene.h"

namespace hdrcast {

struct AdaptationParams {
  AdaptMode mode = AdaptMode::exp;
  double speed_up = 0.8745;  // exp: 1/s (gap shrinks by 2^(-dt*speed)); asym: stops/s
  double speed_down = 0.8745;
  double clamp_stops = 0.0144;  // clamp: stops per nominal frame (pfstools' 1 %)
  double nominal_fps = 30.0;    // clamp: the frame rate its per-frame limit refers to
  double fixed_key = 0.18;      // none
  bool cut_detection = false;
  double cut_stops = 3.0;
  // Time constant (s) of a first-order low-pass on log2(key) ahead of every mode, so a strobe
  // or a blinking light cannot pump the exposure; 0 turns it off.
  double smoothing = 0.2;

  static AdaptationParams from_scene(const Scene& scene);
};

struct AdaptationStep {
  double target = 0;      // what adaptation aims at: the key, sanitised and smoothed
  double adapted = 0;     // the damped value after this step
  bool cut = false;       // a scene cut was detected and the state jumped
  bool rejected = false;  // the key was not finite and positive; the previous target was kept
};

// asym: Unreal's rule in log2 units: linear at `speed` stops/s while further than this from
// the target, exponential closer, slopes matched.
constexpr double kAsymNearStops = 1.5;
// The adapted luminance's range: above any float luminance (FLT_MAX is 3.4e38), so a frame at
// the largest RGBE value (1.7e38) is adapted to as any other.
constexpr double kMinLuminance = 1e-30, kMaxLuminance = 3.5e38;
// The smoothed target and the mode are advanced together on a fixed clock of this many steps
// a second, so any frame rate dividing it (24, 30, 60, 120, 240), and any hitch of whole such
// periods, computes exactly the same curve. Longer gaps use at most kMaxSubsteps steps.
constexpr double kSubstepsPerSecond = 240;
constexpr int kMaxSubsteps = 4096;

class Adaptation {
 public:
  // Advances by `dt` seconds towards `key`. The first call starts adapted to its own key.
  AdaptationStep advance(double key, double dt, const AdaptationParams& params);
  void reset() { *this = Adaptation(); }
  bool started() const { return started_; }
  double adapted() const { return adapted_; }

 private:
  bool started_ = false;
  double adapted_ = 0.18;
  double smoothed_log2_ = 0;  // the low-passed log2(key)
  double last_key_ = 0.18;    // the previous accepted key, for cut detection
  void substep(double target_log2, double h, const AdaptationParams& p);
  bool cut_pending_ = false;  // the previous key jumped; a cut if this one stays there
  double cut_candidate_ = 0;
};

// 1 - 2^(-dt * speed), accurate for tiny and huge dt * speed.
double closing_fraction(double dt, double speed);

}  // namespace hdrcast
