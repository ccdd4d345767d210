// The adaptation's frequency response: a square-wave key (the strobe generator's lit and unlit
// frames) at a given rate, and the modulation the exposure keeps of it, in dB.
#pragma once

#include <vector>

#include "exposure/adaptation.h"
#include "scene/scene.h"

namespace hdrcast {

struct FrequencyPoint {
  double hz = 0;
  double key_stops = 0;       // amplitude of the key's fundamental, log2 units
  double exposure_stops = 0;  // amplitude of the exposure's at the same frequency
  double gain_db = 0;         // 20 log10(exposure / key); -infinity for a fixed exposure
};

// Plays a key that switches between `lit` and `unlit` (half a period each) through the scene's
// adaptation at its frame rate, for each frequency below the scene's Nyquist rate: 20 s to
// settle, then a whole number of periods (at least 10 s) measured by one DFT bin.
std::vector<FrequencyPoint> frequency_response(const Scene& scene, double lit, double unlit,
                                               const std::vector<double>& hz);

// The frequencies the reports use: 0.5, 2, 5 and 10 Hz.
std::vector<double> standard_strobe_rates();

}  // namespace hdrcast
