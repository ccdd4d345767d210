// Conversion of Radiance XYZE pixels (CIE XYZ, equal-energy white) to linear Rec.709 RGB.
#pragma once

#include <array>
#include <cstddef>

namespace hdrcast {

// Row-major 3x3: rgb = M * xyz. Bradford adaptation from illuminant E (Radiance's white) to
// D65, then the Rec.709 XYZ-to-RGB matrix, so XYZ (1, 1, 1) becomes RGB (1, 1, 1).
const std::array<float, 9>& xyz_to_rec709_matrix();

void xyz_to_rec709_in_place(float* pixels, size_t count);

}  // namespace hdrcast
