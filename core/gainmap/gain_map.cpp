// make_gain_map: the boost of every pixel in double, averaged in stops over its block, then the
// frame's range and the 8-bit encode; apply_gain_map: the decoder's side, for the tests and the
// error table.
#include "gainmap/gain_map.h"

#include <algorithm>
#include <cmath>

namespace hdrcast {

double sdr_luminance(double ls, const ToneKernelParams& tone) {
  if (!(ls > 0)) return 0;
  if (tone.white > 0) {
    const double w = tone.white;
    return ls < w ? ls * (1 + ls / (w * w)) / (1 + ls) : 1.0;
  }
  return ls / (1 + ls);
}

void make_gain_map(const FloatImage& frame, const ToneKernelParams& tone,
                   const GainMapSettings& settings, GainMap& out) {
  const int s = std::max(1, settings.scale);
  out.width = (frame.width + s - 1) / s;
  out.height = (frame.height + s - 1) / s;
  std::vector<double>& stops = out.block_stops;
  std::vector<int>& counts = out.block_counts;
  stops.assign(size_t(out.width) * size_t(out.height), 0.0);
  counts.assign(stops.size(), 0);
  const double exposure = double(tone.exposure) * std::ldexp(1.0, tone.input_scale_log2);
  const double k = settings.offset;
  double peak = 0;
  for (int y = 0; y < frame.height; ++y) {
    const float* row = frame.row(y);
    const size_t block_row = size_t(y / s) * size_t(out.width);
    for (int x = 0; x < frame.width; ++x) {
      const float* p = row + size_t(x) * 3;
      double l = double(tone.weights[0]) * double(p[0]) + double(tone.weights[1]) * double(p[1]) +
                 double(tone.weights[2]) * double(p[2]);
      if (!(l > 0)) l = 0;  // NaN and negatives are black, as in the kernels
      const double ls = std::min(l * exposure, 1e30);
      peak = std::max(peak, ls);
      const double ld = std::min(sdr_luminance(ls, tone), 1.0);
      const size_t b = block_row + size_t(x / s);
      stops[b] += std::log2((ls + k) / (ld + k));
      ++counts[b];
    }
  }
  double lo = 1e300, hi = -1e300;
  for (size_t b = 0; b < stops.size(); ++b) {
    stops[b] /= std::max(1, counts[b]);
    lo = std::min(lo, stops[b]);
    hi = std::max(hi, stops[b]);
  }
  if (stops.empty()) lo = hi = 0;
  GainMapMetadata& m = out.metadata;
  m.min_log2 = std::clamp(lo, -settings.max_stops, settings.max_stops);
  m.max_log2 = std::clamp(hi, m.min_log2 + 1.0 / 64, settings.max_stops + 1.0 / 64);
  m.gamma = settings.gamma;
  m.offset_sdr = m.offset_hdr = k;
  out.peak_log2 = peak > 0 ? std::log2(peak) : -1e300;
  m.capacity_min_log2 = 0;
  m.capacity_max_log2 = std::clamp(out.peak_log2, 1.0 / 64, settings.max_stops);
  out.values.resize(stops.size());
  const double range = m.max_log2 - m.min_log2;
  for (size_t b = 0; b < stops.size(); ++b) {
    const double g = std::clamp((stops[b] - m.min_log2) / range, 0.0, 1.0);
    out.values[b] = uint8_t(std::lround(std::pow(g, m.gamma) * 255));
  }
}

void apply_gain_map(const FloatImage& sdr_linear, const std::vector<uint8_t>& values, int mw,
                    int mh, const GainMapMetadata& m, double headroom_log2, FloatImage& out) {
  out.resize(sdr_linear.width, sdr_linear.height);
  const double weight = std::clamp(
      (headroom_log2 - m.capacity_min_log2) / (m.capacity_max_log2 - m.capacity_min_log2), 0.0,
      1.0);
  // The gain of each stored value, in stops, once.
  double gain[256];
  for (int v = 0; v < 256; ++v)
    gain[v] = (std::pow(v / 255.0, 1 / m.gamma) * (m.max_log2 - m.min_log2) + m.min_log2) * weight;
  const double sx = double(mw) / sdr_linear.width, sy = double(mh) / sdr_linear.height;
  for (int y = 0; y < sdr_linear.height; ++y) {
    // Bilinear, sample centres aligned: the gain map's value j sits at ((j + 0.5) / sx) pixels.
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, double(mh - 1));
    const int y0 = int(fy), y1 = std::min(y0 + 1, mh - 1);
    const double ty = fy - y0;
    const float* in = sdr_linear.row(y);
    float* o = out.row(y);
    for (int x = 0; x < sdr_linear.width; ++x) {
      const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, double(mw - 1));
      const int x0 = int(fx), x1 = std::min(x0 + 1, mw - 1);
      const double tx = fx - x0;
      auto at = [&](int yy, int xx) { return gain[values[size_t(yy) * size_t(mw) + size_t(xx)]]; };
      const double g = (at(y0, x0) * (1 - tx) + at(y0, x1) * tx) * (1 - ty) +
                       (at(y1, x0) * (1 - tx) + at(y1, x1) * tx) * ty;
      const double boost = std::exp2(g);
      for (int c = 0; c < 3; ++c)
        o[x * 3 + c] = float((double(in[x * 3 + c]) + m.offset_sdr) * boost - m.offset_hdr);
    }
  }
}

}  // namespace hdrcast
