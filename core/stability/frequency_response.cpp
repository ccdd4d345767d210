// A square-wave key through the adaptation, and the exposure's fundamental against the key's.
#include "stability/frequency_response.h"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "tonemap/tone_mapper.h"

namespace hdrcast {

std::vector<double> standard_strobe_rates() {
  return {0.5, 2.0, 5.0, 10.0};
}

std::vector<FrequencyPoint> frequency_response(const Scene& scene, double lit, double unlit,
                                               const std::vector<double>& hz) {
  std::vector<FrequencyPoint> out;
  const double fps = scene.fps;
  const AdaptationParams params = AdaptationParams::from_scene(scene);
  for (double f : hz) {
    if (!(f > 0) || f >= fps / 2) continue;  // at or past Nyquist the frames cannot carry it
    const int64_t settle = int64_t(std::ceil(20.0 * fps));
    const int64_t periods = int64_t(std::ceil(10.0 * f));
    const int64_t measured = int64_t(std::llround(double(periods) * fps / f));
    Adaptation adaptation;
    std::vector<double> keys, exposures;
    for (int64_t n = 0; n < settle + measured; ++n) {
      const double phase = double(n) * f / fps;
      const double key = phase - std::floor(phase) < 0.5 ? lit : unlit;
      const AdaptationStep step = adaptation.advance(key, 1.0 / fps, params);
      if (n < settle) continue;
      keys.push_back(std::log2(key));
      exposures.push_back(std::log2(exposure_for(scene.tonemap, step.adapted)));
    }
    // One DFT bin of each series about its mean (the mean would leak in where the rate does
    // not divide the frame rate).
    auto bin = [&](const std::vector<double>& x) {
      double mean = 0;
      for (double v : x) mean += v / double(x.size());
      std::complex<double> sum;
      for (size_t n = 0; n < x.size(); ++n)
        sum += (x[n] - mean) * std::polar(1.0, -2 * std::numbers::pi * f * double(n) / fps);
      return sum;
    };
    const std::complex<double> key_bin = bin(keys), exposure_bin = bin(exposures);
    FrequencyPoint p;
    p.hz = f;
    p.key_stops = 2 * std::abs(key_bin) / double(measured);
    p.exposure_stops = 2 * std::abs(exposure_bin) / double(measured);
    // A fixed exposure has no modulation at all (the DFT of a constant is rounding noise).
    p.gain_db = p.exposure_stops > 1e-12 * p.key_stops
                    ? 20 * std::log10(p.exposure_stops / p.key_stops)
                    : -std::numeric_limits<double>::infinity();
    out.push_back(p);
  }
  return out;
}

}  // namespace hdrcast
