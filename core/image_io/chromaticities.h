// Linear RGB of other primaries to the Rec.709 primaries the tone map assumes: the file's
// chromaticities (OpenEXR's attribute: red, green, blue and white x, y) to XYZ, a Bradford
// adaptation of its white to D65 where the whites differ, and XYZ to Rec.709.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "base/color_matrix.h"
#include "base/image.h"

namespace hdrcast {

using Chromaticities = std::array<float, 8>;  // rx ry gx gy bx by wx wy

constexpr Chromaticities kRec709Chromaticities = {0.64f, 0.33f, 0.30f,   0.60f,
                                                  0.15f, 0.06f, 0.3127f, 0.3290f};

// Whether `c` are Rec.709's primaries and D65 (to 1e-4): no conversion needed.
bool is_rec709(const Chromaticities& c);
// The matrix taking linear RGB of primaries `c` to linear Rec.709; false (and `out` untouched)
// when `c` is degenerate (no three independent primaries, a white with y = 0).
bool to_rec709_matrix(const Chromaticities& c, ColorMatrix& out);

// A frame's RGB of primaries `c` converted in place to Rec.709 (nothing when they are
// Rec.709's); `converted` says whether it was. False, `image` untouched, when `c` is
// degenerate; `error` then names `path`.
bool convert_to_rec709(const Chromaticities& c, const std::string& path, FloatImage& image,
                       bool& converted, std::string& error);

}  // namespace hdrcast
