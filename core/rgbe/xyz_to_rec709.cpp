// The XYZ to Rec.709 matrix, derived once in double from the published primaries.
#include "rgbe/xyz_to_rec709.h"

#include "base/color_matrix.h"

namespace hdrcast {
namespace {

using Mat = ColorMatrix;

Mat build() {
  // IEC 61966-2-1 (sRGB, Rec.709 primaries, D65) XYZ to linear RGB.
  const Mat xyz_to_709 = {3.2404542, -1.5371385, -0.4985314, -0.9692660, 1.8760108,
                          0.0415560, 0.0556434,  -0.2040259, 1.0572252};
  // Bradford cone response matrix and its inverse (Lindbloom, "Chromatic Adaptation").
  const Mat bradford = {0.8951000, 0.2664000, -0.1614000, -0.7502000, 1.7135000,
                        0.0367000, 0.0389000, -0.0685000, 1.0296000};
  const Mat bradford_inv = {0.9869929, -0.1470543, 0.1599627, 0.4323053, 0.5183603,
                            0.0492912, -0.0085287, 0.0400428, 0.9684867};
  const std::array<double, 3> white_e = {1.0, 1.0, 1.0};
  const std::array<double, 3> white_d65 = {0.95047, 1.0, 1.08883};
  const auto src = times(bradford, white_e);
  const auto dst = times(bradford, white_d65);
  const Mat adapt =
      multiply(bradford_inv,
               multiply(diagonal({dst[0] / src[0], dst[1] / src[1], dst[2] / src[2]}), bradford));
  const Mat m = multiply(xyz_to_709, adapt);
  // Normalise rows so that the white maps to exactly 1 (the published digits are rounded).
  Mat out{};
  for (int i = 0; i < 3; ++i) {
    const double row = m[3 * i] + m[3 * i + 1] + m[3 * i + 2];
    for (int j = 0; j < 3; ++j) out[3 * i + j] = m[3 * i + j] / row;
  }
  return out;
}

}  // namespace

const std::array<float, 9>& xyz_to_rec709_matrix() {
  static const std::array<float, 9> m = to_float(build());
  return m;
}

void xyz_to_rec709_in_place(float* pixels, size_t count) {
  apply_in_place(xyz_to_rec709_matrix(), pixels, count);
}

}  // namespace hdrcast
