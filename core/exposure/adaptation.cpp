// The adaptation modes, each an exact solution over the elapsed time.
#include "exposure/adaptation.h"

#include <algorithm>
#include <cmath>

namespace hdrcast {

AdaptationParams AdaptationParams::from_scene(const Scene& s) {
  AdaptationParams p;
  p.mode = s.adaptation.mode;
  p.speed_up = s.adaptation.speed_up;
  p.speed_down = s.adaptation.speed_down;
  p.clamp_stops = s.adaptation.clamp_stops;
  p.nominal_fps = s.fps;
  p.fixed_key = s.adaptation.fixed_key;
  p.cut_detection = s.adaptation.cut_detection;
  p.cut_stops = s.adaptation.cut_stops;
  p.smoothing = s.adaptation.smoothing;
  return p;
}

double closing_fraction(double dt, double speed) {
  return -std::expm1(-dt * speed * std::log(2.0));
}

namespace {

// Unreal's linear-far, exponential-near approach, solved exactly: the gap in stops after dt.
double asym_gap_after(double gap, double dt, double speed) {
  const double near = kAsymNearStops;
  if (gap > near) {
    const double linear_time = (gap - near) / speed;
    if (dt <= linear_time) return gap - speed * dt;
    dt -= linear_time;
    gap = near;
  }
  return gap * std::exp(-(speed / near) * dt);  // d(gap)/dt = -(speed/near) gap: slopes meet
}

}  // namespace

AdaptationStep Adaptation::advance(double key, double dt, const AdaptationParams& p) {
  AdaptationStep step;
  if (!(dt >= 0) || !std::isfinite(dt)) dt = 0;
  if (!(key > 0) || !std::isfinite(key)) {
    step.rejected = true;
    key = started_ ? last_key_ : p.fixed_key;
  }
  key = std::clamp(key, kMinLuminance, kMaxLuminance);
  if (p.mode == AdaptMode::none) {
    adapted_ = std::clamp(p.fixed_key, kMinLuminance, kMaxLuminance);
    started_ = true;
    step.target = step.adapted = adapted_;
    return step;
  }
  if (!started_) {  // no white or black first frame: start where the first frame is
    started_ = true;
    adapted_ = last_key_ = key;
    smoothed_log2_ = std::log2(key);
    step.target = step.adapted = key;
    return step;
  }
  if (p.cut_detection && !step.rejected) {
    if (cut_pending_ && std::abs(std::log2(key / cut_candidate_)) < p.cut_stops / 2) {
      step.cut = true;  // the new level held for a second frame: a cut, not a flash
      cut_pending_ = false;
    } else {
      cut_pending_ = std::abs(std::log2(key / last_key_)) > p.cut_stops;
      cut_candidate_ = key;
    }
  }
  last_key_ = key;
  if (step.cut) {
    smoothed_log2_ = std::log2(key);
    adapted_ = key;
    step.target = step.adapted = key;
    return step;
  }
  const int n =
      dt > 0 ? std::clamp(int(std::ceil(dt * kSubstepsPerSecond - 1e-9)), 1, kMaxSubsteps) : 1;
  for (int i = 0; i < n; ++i) substep(std::log2(key), dt / n, p);
  step.target = std::clamp(std::exp2(smoothed_log2_), kMinLuminance, kMaxLuminance);
  step.adapted = adapted_;
  return step;
}

void Adaptation::substep(double k2, double h, const AdaptationParams& p) {
  // Stage 1: the low-passed target, exact for a key held over h.
  if (p.smoothing > 0) {
    const double before = smoothed_log2_;
    smoothed_log2_ += (k2 - smoothed_log2_) * -std::expm1(-h / p.smoothing);
    smoothed_log2_ = std::clamp(smoothed_log2_, std::min(before, k2), std::max(before, k2));
  } else {
    smoothed_log2_ = k2;
  }
  const double target = std::clamp(std::exp2(smoothed_log2_), kMinLuminance, kMaxLuminance);
  // Stage 2: the mode, exact over h for the target it is given.
  const double before = adapted_;
  if (p.mode == AdaptMode::exp) {
    const double speed = target > adapted_ ? p.speed_up : p.speed_down;
    adapted_ += (target - adapted_) * closing_fraction(h, speed);
  } else if (p.mode == AdaptMode::asym) {
    const double gap = std::log2(target / adapted_);  // > 0: brightening
    const double speed = gap > 0 ? p.speed_up : p.speed_down;
    const double left = asym_gap_after(std::abs(gap), h, speed);
    adapted_ = target * std::exp2(gap > 0 ? -left : left);
  } else {  // clamp: the article's per-frame limit, as a rate at the nominal frame rate
    const double gap = std::log2(target / adapted_);
    const double limit = p.clamp_stops * h * p.nominal_fps;
    adapted_ *= std::exp2(std::clamp(gap, -limit, limit));
  }
  // Rounding must never carry the value past the target or back past where it was.
  adapted_ = std::clamp(adapted_, std::min(before, target), std::max(before, target));
  adapted_ = std::clamp(adapted_, kMinLuminance, kMaxLuminance);
}

}  // namespace hdrcast
