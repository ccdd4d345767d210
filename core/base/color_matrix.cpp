// 3x3 colour matrices: product, inverse by cofactors, application to pixels.
#include "base/color_matrix.h"

#include <cmath>

namespace hdrcast {

ColorMatrix multiply(const ColorMatrix& a, const ColorMatrix& b) {
  ColorMatrix c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}

bool invert(const ColorMatrix& a, ColorMatrix& out) {
  const auto at = [&](int i, int j) { return a[3 * size_t(i) + size_t(j)]; };
  const double det = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
                     at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0)) +
                     at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
  if (!std::isfinite(det) || std::fabs(det) < 1e-12) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      out[3 * size_t(i) + size_t(j)] = (at(i1, j1) * at(i2, j2) - at(i1, j2) * at(i2, j1)) / det;
    }
  return true;
}

ColorMatrix diagonal(const std::array<double, 3>& d) {
  return {d[0], 0, 0, 0, d[1], 0, 0, 0, d[2]};
}

std::array<double, 3> times(const ColorMatrix& m, const std::array<double, 3>& v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

void apply_in_place(const std::array<float, 9>& m, float* pixels, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    float* p = pixels + 3 * i;
    const float x = p[0], y = p[1], z = p[2];
    p[0] = m[0] * x + m[1] * y + m[2] * z;
    p[1] = m[3] * x + m[4] * y + m[5] * z;
    p[2] = m[6] * x + m[7] * y + m[8] * z;
  }
}

std::array<float, 9> to_float(const ColorMatrix& m) {
  std::array<float, 9> f{};
  for (size_t i = 0; i < 9; ++i) f[i] = float(m[i]);
  return f;
}

}  // namespace hdrcast
