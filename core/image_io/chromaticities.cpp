// The primaries' matrices: RGB to XYZ from chromaticities, Bradford white adaptation, inverse.
#include "image_io/chromaticities.h"

#include <cmath>
#include <cstddef>

namespace hdrcast {
namespace {

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
  return m;
}

bool invert(const Matrix3& a, Matrix3& out) {
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!std::isfinite(det) || std::fabs(det) < 1e-12) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      out[i][j] = (a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]) / det;
    }
  return true;
}

std::array<double, 3> xyz_of(double x, double y) {
  return {x / y, 1.0, (1 - x - y) / y};
}

// RGB to XYZ for primaries `c`: the primaries' XYZ scaled so that RGB (1, 1, 1) is the white.
bool rgb_to_xyz(const Chromaticities& c, Matrix3& out) {
  // A primary's y may be negative (AP0's blue), never 0; the white's is positive.
  for (int k = 1; k < 7; k += 2)
    if (!std::isfinite(c[size_t(k)]) || std::fabs(c[size_t(k)]) < 1e-9f) return false;
  if (!(c[7] > 0)) return false;
  Matrix3 p{};
  for (int k = 0; k < 3; ++k) {
    const auto v = xyz_of(c[2 * k], c[2 * k + 1]);
    for (int i = 0; i < 3; ++i) p[i][k] = v[i];
  }
  Matrix3 inv;
  if (!invert(p, inv)) return false;
  const auto w = xyz_of(c[6], c[7]);
  for (int k = 0; k < 3; ++k) {
    const double s = inv[k][0] * w[0] + inv[k][1] * w[1] + inv[k][2] * w[2];
    for (int i = 0; i < 3; ++i) out[i][k] = p[i][k] * s;
  }
  return true;
}

// Bradford's cone response (Lam 1985), for adapting one white to another.
constexpr Matrix3 kBradford = {
    {{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};

Matrix3 bradford(double wx, double wy, double tx, double ty) {
  const auto from = xyz_of(wx, wy), to = xyz_of(tx, ty);
  std::array<double, 3> cf{}, ct{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      cf[size_t(i)] += kBradford[i][k] * from[size_t(k)];
      ct[size_t(i)] += kBradford[i][k] * to[size_t(k)];
    }
  Matrix3 scale{};
  for (int i = 0; i < 3; ++i) scale[i][i] = ct[size_t(i)] / cf[size_t(i)];
  Matrix3 inv;
  invert(kBradford, inv);
  return multiply(inv, multiply(scale, kBradford));
}

}  // namespace

bool is_rec709(const Chromaticities& c) {
  for (size_t i = 0; i < c.size(); ++i)
    if (std::fabs(c[i] - kRec709Chromaticities[i]) > 1e-4f) return false;
  return true;
}

bool to_rec709_matrix(const Chromaticities& c, Matrix3& out) {
  Matrix3 src, dst, dst_inv;
  if (!rgb_to_xyz(c, src) || !rgb_to_xyz(kRec709Chromaticities, dst) || !invert(dst, dst_inv))
    return false;
  const Chromaticities& d = kRec709Chromaticities;
  const bool same_white = std::fabs(c[6] - d[6]) < 1e-4f && std::fabs(c[7] - d[7]) < 1e-4f;
  const Matrix3 adapt =
      same_white ? Matrix3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}} : bradford(c[6], c[7], d[6], d[7]);
  out = multiply(dst_inv, multiply(adapt, src));
  return true;
}

void apply_matrix(const Matrix3& m, float* rgb, size_t count) {
  const float a[9] = {float(m[0][0]), float(m[0][1]), float(m[0][2]),
                      float(m[1][0]), float(m[1][1]), float(m[1][2]),
                      float(m[2][0]), float(m[2][1]), float(m[2][2])};
  for (size_t i = 0; i < count; ++i) {
    float* p = rgb + 3 * i;
    const float r = p[0], g = p[1], b = p[2];
    p[0] = a[0] * r + a[1] * g + a[2] * b;
    p[1] = a[3] * r + a[4] * g + a[5] * b;
    p[2] = a[6] * r + a[7] * g + a[8] * b;
  }
}

}  // namespace hdrcast
