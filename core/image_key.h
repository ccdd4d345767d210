// The image key (log-average luminance, Reinhard 2002 eq. 1): the double-precision reference.
#pragma once

#include "image.h"

namespace hdrcast {

// Rec.709 luminance weights, as the DirectX HDR samples use.
constexpr double kLumR = 0.2126, kLumG = 0.7152, kLumB = 0.0722;

// exp(mean(log(delta + L))) over every pixel, in double. Negative and nonfinite luminance
// count as 0 (black), so the key is always finite and positive.
double reference_key(const FloatImage& image, double delta = 1e-4);

// The largest luminance in the image (nonfinite values skipped).
double max_luminance(const FloatImage& image);

}  // namespace hdrcast
