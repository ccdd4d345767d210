// Conversions between the scene and the live parameters.
#include "exposure/live_params.h"

namespace hdrcast {

LiveParams LiveParams::from_scene(const Scene& s) {
  LiveParams p;
  p.middle_grey = s.tonemap.middle_grey;
  p.white = s.tonemap.white;
  p.exposure_bias = s.tonemap.exposure_bias;
  p.mode = s.adaptation.mode;
  p.speed_up = s.adaptation.speed_up;
  p.speed_down = s.adaptation.speed_down;
  p.quality = s.quality;
  p.hdr_max_stops = s.hdr_max_stops;
  return p;
}

void LiveParams::apply_to(Scene& s) const {
  s.tonemap.middle_grey = middle_grey;
  s.tonemap.white = white;
  s.tonemap.exposure_bias = exposure_bias;
  s.adaptation.mode = mode;
  s.adaptation.speed_up = speed_up;
  s.adaptation.speed_down = speed_down;
  s.quality = quality;
  s.hdr_max_stops = hdr_max_stops;
}

}  // namespace hdrcast
