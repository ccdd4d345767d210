// Row-major 3x3 colour matrices (rgb = M * xyz): the product, the inverse, and one applied to
// interleaved float RGB pixels. Used by the XYZE conversion and the primaries of float frames.
#pragma once

#include <array>
#include <cstddef>

namespace hdrcast {

using ColorMatrix = std::array<double, 9>;

ColorMatrix multiply(const ColorMatrix& a, const ColorMatrix& b);
// False when `a` has no inverse (a determinant of about 0).
bool invert(const ColorMatrix& a, ColorMatrix& out);
ColorMatrix diagonal(const std::array<double, 3>& d);
std::array<double, 3> times(const ColorMatrix& m, const std::array<double, 3>& v);
// `count` interleaved RGB pixels in place, in float (each row's three products added in order).
void apply_in_place(const std::array<float, 9>& m, float* pixels, size_t count);
std::array<float, 9> to_float(const ColorMatrix& m);

}  // namespace hdrcast
