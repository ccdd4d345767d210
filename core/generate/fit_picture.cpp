// Centre cut and bilinear resampling of a float picture (box-filtered first when shrinking).
#include "generate/fit_picture.h"

#include <algorithm>
#include <cmath>

namespace hdrcast {
namespace {

// Halves `img` in both directions by 2x2 means (an odd last row or column is kept as is).
FloatImage halve(const FloatImage& img) {
  FloatImage out;
  out.resize(std::max(1, img.width / 2), std::max(1, img.height / 2));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int x0 = std::min(2 * x, img.width - 1), x1 = std::min(2 * x + 1, img.width - 1);
        const int y0 = std::min(2 * y, img.height - 1), y1 = std::min(2 * y + 1, img.height - 1);
        const auto at = [&](int xx, int yy) { return img.row(yy)[3 * xx + c]; };
        out.row(y)[3 * x + c] = 0.25f * (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1));
      }
  return out;
}

}  // namespace

void fit_picture(const FloatImage& in, int width, int height, FloatImage& out) {
  // The centred cut with the frame's aspect ratio, in input pixels.
  double cut_w = in.width, cut_h = in.height;
  if (cut_w * height > cut_h * width)
    cut_w = cut_h * width / height;
  else
    cut_h = cut_w * height / width;
  double x_off = (in.width - cut_w) / 2, y_off = (in.height - cut_h) / 2;
  // Shrinking by more than two: halve first so every input pixel counts.
  FloatImage halved;
  const FloatImage* src = &in;
  while (cut_w > 2.0 * width && src->width >= 2 && src->height >= 2) {
    halved = halve(*src);
    src = &halved;
    cut_w /= 2;
    cut_h /= 2;
    x_off /= 2;
    y_off /= 2;
  }
  out.resize(width, height);
  const double sx = cut_w / width, sy = cut_h / height;
  for (int y = 0; y < height; ++y) {
    const double fy = std::clamp(y_off + (y + 0.5) * sy - 0.5, 0.0, double(src->height - 1));
    const int y0 = int(fy), y1 = std::min(y0 + 1, src->height - 1);
    const float ty = float(fy - y0);
    float* o = out.row(y);
    for (int x = 0; x < width; ++x) {
      const double fx = std::clamp(x_off + (x + 0.5) * sx - 0.5, 0.0, double(src->width - 1));
      const int x0 = int(fx), x1 = std::min(x0 + 1, src->width - 1);
      const float tx = float(fx - x0);
      const float* a = src->row(y0);
      const float* b = src->row(y1);
      for (int c = 0; c < 3; ++c) {
        const float top = a[3 * x0 + c] + tx * (a[3 * x1 + c] - a[3 * x0 + c]);
        const float bottom = b[3 * x0 + c] + tx * (b[3 * x1 + c] - b[3 * x0 + c]);
        o[3 * x + c] = top + ty * (bottom - top);
      }
    }
  }
}

}  // namespace hdrcast
