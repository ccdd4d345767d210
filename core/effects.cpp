// Blue shift and bloom.
#include "effects.h"

#include <algorithm>
#include <cmath>

#include "image_key.h"

namespace hdrcast {

double blue_shift_amount(double adapted) { return std::clamp(1.0 - (adapted + 1.5) / 4.1, 0.0, 1.0); }

std::array<float, 9> blue_shift_matrix(double adapted) {
  const double k = blue_shift_amount(adapted);
  const double tint[3] = {1.05, 0.97, 1.27}, lum[3] = {kLumR, kLumG, kLumB};
  std::array<float, 9> m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[size_t(3 * i + j)] = float((i == j ? 1 - k : 0.0) + k * tint[i] * lum[j]);
  return m;
}

void apply_blue_shift(FloatImage& image, double adapted) {
  if (blue_shift_amount(adapted) == 0) return;  // daylight: the identity, skipped
  const auto m = blue_shift_matrix(adapted);
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    float* p = &image.rgb[3 * i];
    const float r = p[0], g = p[1], b = p[2];
    p[0] = m[0] * r + m[1] * g + m[2] * b;
    p[1] = m[3] * r + m[4] * g + m[5] * b;
    p[2] = m[6] * r + m[7] * g + m[8] * b;
  }
}

void Bloom::compute(const FloatImage& scene, double e, const BloomSettings& s) {
  const int w = std::max(1, (scene.width + 3) / 4), h = std::max(1, (scene.height + 3) / 4);
  small_.resize(w, h);
  // 4x4 means, then the bright pass (NaN and Inf in the scene count as black and as bright).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (int yy = 4 * y; yy < std::min(scene.height, 4 * y + 4); ++yy)
        for (int xx = 4 * x; xx < std::min(scene.width, 4 * x + 4); ++xx, ++n)
          for (int c = 0; c < 3; ++c) {
            const double v = scene.row(yy)[3 * size_t(xx) + c];
            sum[c] += std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 1e30);
          }
      float* o = small_.row(y) + 3 * size_t(x);
      for (int c = 0; c < 3; ++c) {
        const double v = std::max(sum[c] / n * e - s.threshold, 0.0);
        o[c] = float(v / (s.offset + v));
      }
    }
  // Separable Gaussian, 15 taps, deviation 3, edges clamped; weights normalised to 1.
  float weights[15];
  double total = 0;
  for (int k = 0; k < 15; ++k) {
    weights[k] = float(std::exp(-(k - 7) * (k - 7) / (2.0 * 9.0)));
    total += double(weights[k]);
  }
  for (float& wgt : weights) wgt = float(double(wgt) / total);
  FloatImage tmp;
  tmp.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int k = 0; k < 15; ++k) acc += weights[k] * small_.row(y)[3 * size_t(std::clamp(x + k - 7, 0, w - 1)) + c];
        tmp.row(y)[3 * size_t(x) + c] = acc;
      }
  blurred_.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int k = 0; k < 15; ++k) acc += weights[k] * tmp.row(std::clamp(y + k - 7, 0, h - 1))[3 * size_t(x) + c];
        blurred_.row(y)[3 * size_t(x) + c] = acc * float(s.strength);
      }
}

void Bloom::row(int y, int width, int height, float* out) const {
  const int w = blurred_.width, h = blurred_.height;
  // Texel centres of the quarter image sit at 4x + 1.5 in the full frame.
  const double fy = std::clamp((y + 0.5) * h / height - 0.5, 0.0, double(h - 1));
  const int y0 = int(fy), y1 = std::min(y0 + 1, h - 1);
  const float ty = float(fy - y0);
  for (int x = 0; x < width; ++x) {
    const double fx = std::clamp((x + 0.5) * w / width - 0.5, 0.0, double(w - 1));
    const int x0 = int(fx), x1 = std::min(x0 + 1, w - 1);
    const float tx = float(fx - x0);
    for (int c = 0; c < 3; ++c) {
      const float a = blurred_.row(y0)[3 * size_t(x0) + c], b = blurred_.row(y0)[3 * size_t(x1) + c];
      const float d = blurred_.row(y1)[3 * size_t(x0) + c], e = blurred_.row(y1)[3 * size_t(x1) + c];
      const float top = a + (b - a) * tx, bottom = d + (e - d) * tx;
      out[3 * size_t(x) + c] = top + (bottom - top) * ty;
    }
  }
}

}  // namespace hdrcast
