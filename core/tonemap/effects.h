// The DirectX HDRLighting sample's optional effects, built only when a scene asks for them:
// blue shift under low adapted luminance, and bloom (bright pass, blur, added after the curve).
#pragma once

#include <array>
#include <vector>

#include "base/image.h"
#include "scene/scene.h"

namespace hdrcast {

// Blue shift as the SDK's final pass does it, ahead of the tone map:
//   k = saturate(1 - (adapted + 1.5) / 4.1); c = lerp(c, dot(c, lum) * (1.05, 0.97, 1.27), k)
// which for one frame is the 3x3 matrix (1 - k) I + k tint lum^T.
std::array<float, 9> blue_shift_matrix(double adapted);
double blue_shift_amount(double adapted);  // k
void apply_blue_shift(FloatImage& image, double adapted);

// Bloom: the scene scaled to a quarter in each direction (4x4 means), the SDK's bright pass
//   c = max(c * middle_grey / (adapted + 0.001) - threshold, 0); c /= offset + c
// then a separable 15-tap Gaussian (deviation 3, as the SDK's bloom passes), and strength.
// The result is in display units and is added to the tone-mapped values, before encoding.
class Bloom {
 public:
  // Also fixes the output columns' weights for frames of scene.width.
  void compute(const FloatImage& scene, double bright_pass_exposure, const BloomSettings& s);
  // The bloom for display row y of a `height`-row frame of the computed width, bilinearly
  // upsampled, into out (3 floats a pixel); `blend` is the caller's scratch. Reads only, so
  // rows may be made on several threads at once, each with its own scratch.
  void row(int y, int height, float* out, std::vector<float>& blend) const;
  int width() const { return int(columns_.size()); }
  const FloatImage& quarter() const { return blurred_; }

 private:
  struct Column {
    int x0, x1;
    float t;
  };
  FloatImage small_, blurred_, tmp_;
  std::vector<Column> columns_;
};

}  // namespace hdrcast
