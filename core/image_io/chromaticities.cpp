// The primaries' matrices: RGB to XYZ from chromaticities, Bradford white adaptation.
#include "image_io/chromaticities.h"

#include <fmt/format.h>

#include <cmath>

namespace hdrcast {
namespace {

std::array<double, 3> xyz_of(double x, double y) {
  return {x / y, 1.0, (1 - x - y) / y};
}

// RGB to XYZ for primaries `c`: the primaries' XYZ scaled so that RGB (1, 1, 1) is the white.
bool rgb_to_xyz(const Chromaticities& c, ColorMatrix& out) {
  // A primary's y may be negative (AP0's blue), never 0; the white's is positive.
  for (size_t k = 1; k < 7; k += 2)
    if (!std::isfinite(c[k]) || std::fabs(c[k]) < 1e-9f) return false;
  if (!(c[7] > 0)) return false;
  ColorMatrix p{};
  for (size_t k = 0; k < 3; ++k) {
    const auto v = xyz_of(double(c[2 * k]), double(c[2 * k + 1]));
    for (size_t i = 0; i < 3; ++i) p[3 * i + k] = v[i];
  }
  ColorMatrix inv;
  if (!invert(p, inv)) return false;
  const auto s = times(inv, xyz_of(double(c[6]), double(c[7])));
  out = multiply(p, diagonal(s));
  return true;
}

// Bradford's cone response (Lam 1985), for adapting one white to another.
constexpr ColorMatrix kBradford = {0.8951, 0.2664, -0.1614, -0.7502, 1.7135,
                                   0.0367, 0.0389, -0.0685, 1.0296};

ColorMatrix bradford(double wx, double wy, double tx, double ty) {
  const auto from = times(kBradford, xyz_of(wx, wy)), to = times(kBradford, xyz_of(tx, ty));
  ColorMatrix inv;
  invert(kBradford, inv);
  return multiply(
      inv, multiply(diagonal({to[0] / from[0], to[1] / from[1], to[2] / from[2]}), kBradford));
}

}  // namespace

bool is_rec709(const Chromaticities& c) {
  for (size_t i = 0; i < c.size(); ++i)
    if (std::fabs(c[i] - kRec709Chromaticities[i]) > 1e-4f) return false;
  return true;
}

bool to_rec709_matrix(const Chromaticities& c, ColorMatrix& out) {
  ColorMatrix src, dst, dst_inv;
  if (!rgb_to_xyz(c, src) || !rgb_to_xyz(kRec709Chromaticities, dst) || !invert(dst, dst_inv))
    return false;
  const Chromaticities& d = kRec709Chromaticities;
  const bool same_white = std::fabs(c[6] - d[6]) < 1e-4f && std::fabs(c[7] - d[7]) < 1e-4f;
  const ColorMatrix adapt = same_white
                                ? diagonal({1, 1, 1})
                                : bradford(double(c[6]), double(c[7]), double(d[6]), double(d[7]));
  out = multiply(dst_inv, multiply(adapt, src));
  return true;
}

bool convert_to_rec709(const Chromaticities& c, const std::string& path, FloatImage& image,
                       bool& converted, std::string& error) {
  converted = false;
  if (is_rec709(c)) return true;
  ColorMatrix m;
  if (!to_rec709_matrix(c, m)) {
    error = fmt::format("{}: chromaticities that make no RGB space", path);
    return false;
  }
  apply_in_place(to_float(m), image.rgb.data(), image.pixel_count());
  converted = true;
  return true;
}

}  // namespace hdrcast
