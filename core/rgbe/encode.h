// Float RGB to RGBE pixels: Radiance's frexp rule, exact scaling, saturation instead of wrap.
#pragma once

#include <cstdint>

#include "base/image.h"

namespace hdrcast {

// E = frexp exponent of max(r, g, b) + 128, m = trunc(c * 256 / 2^e). Values whose maximum
// is at or below 1e-32 become (0, 0, 0, 0); negative and NaN components become 0; values of
// 2^127 and more (and +Inf) saturate to the largest encodable pixel of the same hue.
void float_to_rgbe(float r, float g, float b, uint8_t out[4]);

// Encodes every pixel of `in`, each multiplied by `scale` first (an EXPOSURE to write).
void encode_rgbe_image(const FloatImage& in, RgbeImage& out, double scale = 1.0);

}  // namespace hdrcast
