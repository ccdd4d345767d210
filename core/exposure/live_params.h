// The parameters a viewer may change while a sequence plays, swapped whole so a frame never
// sees half an update: writers publish a new immutable snapshot, each frame takes one.
#pragma once

#include <atomic>
#include <memory>

#include "scene/scene.h"

namespace hdrcast {

struct LiveParams {
  double middle_grey = 0.18;
  double white = 4.0;
  double exposure_bias = 0.0;  // stops
  AdaptMode mode = AdaptMode::exp;
  double speed_up = 0.8745;
  double speed_down = 0.8745;
  int quality = 85;
  double hdr_max_stops = 6;  // Scene::hdr_max_stops

  static LiveParams from_scene(const Scene& scene);
  // The scene with these applied (for the tone map and adaptation of one frame).
  void apply_to(Scene& scene) const;
};

class LiveParamsStore {
 public:
  explicit LiveParamsStore(const LiveParams& initial)
      : current_(std::make_shared<const LiveParams>(initial)) {}
  std::shared_ptr<const LiveParams> snapshot() const {
    return current_.load(std::memory_order_acquire);
  }
  void publish(const LiveParams& next) {
    current_.store(std::make_shared<const LiveParams>(next), std::memory_order_release);
  }

 private:
  std::atomic<std::shared_ptr<const LiveParams>> current_;
};

}  // namespace hdrcast
