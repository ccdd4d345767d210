// How exactly the tone map encodes sRGB: a choice of the scene (scene.h) that the kernels carry
// out (kernels.h), on its own so the scene depends on no kernel.
#pragma once

namespace hdrcast {

enum class SrgbQuality {
  exact,  // every code is the correctly rounded sRGB code of the float linear value: a
          // degree-5 series, and the table (srgb8_lut) near rounding boundaries (on SSE2,
          // where it is the faster, the table alone)
  fast,   // degree-3 series: about 0.5 % of codes one level off (on SSE2 the exact codes:
          // the table is faster there than this series)
};

}  // namespace hdrcast
