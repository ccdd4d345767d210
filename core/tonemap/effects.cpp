// Blue shift and bloom.
#include "tonemap/effects.h"

#include <algorithm>
#include <cmath>

#include "key/key_meter.h"

namespace hdrcast {

double blue_shift_amount(double adapted) {
  return std::clamp(1.0 - (adapted + 1.5) / 4.1, 0.0, 1.0);
}

std::array<float, 9> blue_shift_matrix(double adapted) {
  const double k = blue_shift_amount(adapted);
  const double tint[3] = {1.05, 0.97, 1.27}, lum[3] = {kLumR, kLumG, kLumB};
  std::array<float, 9> m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      m[size_t(3 * i + j)] = float((i == j ? 1 - k : 0.0) + k * tint[i] * lum[j]);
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
  const float threshold = float(s.threshold), offset = float(s.offset);
  // 4x4 means of the exposed scene (NaN as black, Inf as the largest bright value), then the
  // bright pass. The exposure is applied to each pixel in double: near the largest RGBE value
  // it is below float's range.
  for (int y = 0; y < h; ++y) {
    float* o = small_.row(y);
    std::fill(o, o + 3 * size_t(w), 0.0f);
    const int rows = std::min(scene.height, 4 * y + 4) - 4 * y;
    for (int yy = 4 * y; yy < 4 * y + rows; ++yy) {
      const float* in = scene.row(yy);
      for (int x = 0; x < scene.width; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = in[3 * size_t(x) + c];
          o[3 * size_t(x / 4) + c] += float(std::min(v > 0 ? double(v) * e : 0.0, 1e30));
        }
    }
    for (int x = 0; x < w; ++x) {
      const int n = rows * (std::min(scene.width, 4 * x + 4) - 4 * x);
      for (int c = 0; c < 3; ++c) {
        const float v = std::max(o[3 * size_t(x) + c] / float(n) - threshold, 0.0f);
        o[3 * size_t(x) + c] = v / (offset + v);
      }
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
  tmp_.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int k = 0; k < 15; ++k)
          acc += weights[k] * small_.row(y)[3 * size_t(std::clamp(x + k - 7, 0, w - 1)) + c];
        tmp_.row(y)[3 * size_t(x) + c] = acc;
      }
  blurred_.resize(w, h);
  const float strength = float(s.strength);
  for (int y = 0; y < h; ++y) {
    float* o = blurred_.row(y);
    std::fill(o, o + 3 * size_t(w), 0.0f);
    for (int k = 0; k < 15; ++k) {
      const float* in = tmp_.row(std::clamp(y + k - 7, 0, h - 1));
      for (int i = 0; i < 3 * w; ++i) o[i] += weights[k] * in[i];
    }
    for (int i = 0; i < 3 * w; ++i) o[i] *= strength;
  }
  // Texel centres of the quarter image, in full-frame pixels, for each output column.
  columns_.resize(size_t(scene.width));
  for (int x = 0; x < scene.width; ++x) {
    const double fx = std::clamp((x + 0.5) * w / scene.width - 0.5, 0.0, double(w - 1));
    columns_[size_t(x)] = {int(fx), std::min(int(fx) + 1, w - 1), float(fx - int(fx))};
  }
}

void Bloom::row(int y, int height, float* out, std::vector<float>& blend) const {
  const int w = blurred_.width, h = blurred_.height;
  const double fy = std::clamp((y + 0.5) * h / height - 0.5, 0.0, double(h - 1));
  const int y0 = int(fy), y1 = std::min(y0 + 1, h - 1);
  const float ty = float(fy - y0);
  blend.resize(3 * size_t(w));
  const float* a = blurred_.row(y0);
  const float* b = blurred_.row(y1);
  for (int i = 0; i < 3 * w; ++i) blend[size_t(i)] = a[i] + (b[i] - a[i]) * ty;
  for (size_t x = 0; x < columns_.size(); ++x) {
    const Column& col = columns_[x];
    const float* l = &blend[3 * size_t(col.x0)];
    const float* r = &blend[3 * size_t(col.x1)];
    for (int c = 0; c < 3; ++c) out[3 * x + c] = l[c] + (r[c] - l[c]) * col.t;
  }
}

}  // namespace hdrcast
