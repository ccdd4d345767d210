// The tone-mapping inner loops as a table of kernels per instruction set (plain pointers only).
// All instances come from one lane-templated body; the scalar instance is the specification.
#pragma once

#include <cstdint>

#include "base/kernel_isa.h"
#include "rgbe/kernels.h"
#include "scene/srgb_quality.h"

namespace hdrcast {

struct ToneKernelParams {
  float exposure = 1.0f;  // Ls = exposure * L
  float white = 4.0f;     // Ls mapped to 1 (Reinhard 2002 eq. 4); <= 0: Ld = Ls / (1 + Ls)
  bool mirror = false;    // the SDK: per channel c = e*c / (1 + e*c), no sRGB curve
  SrgbQuality srgb = SrgbQuality::exact;
  float weights[3] = {0.2126f, 0.7152f, 0.0722f};
  // Optional: 3 floats a pixel added to the display values after the curve (bloom), for the
  // row being mapped; null for none.
  const float* add = nullptr;
  const float* add_second_row = nullptr;  // float_to_yuv420's second row
  // The input times 2^input_scale_log2 before the curve, with `exposure` as much larger: how an
  // exposure below float's range (a frame near the largest RGBE value, adapted to) is applied
  // exactly. ToneMapper and the reference apply it (into the RGBE decode's scale, or to a copy
  // of each float row); the kernels themselves never see it set.
  int input_scale_log2 = 0;
  bool operator==(const ToneKernelParams&) const = default;
};

struct ToneKernels {
  KernelIsa isa;
  // `count` float RGB pixels to RGBX8 (X = 255), sRGB-encoded unless mirror.
  void (*float_to_rgbx)(const float* rgb, uint8_t* rgbx, int count, const ToneKernelParams& p);
  // The same straight from RGBE pixels, decoded as `decode` says (E < 10, below 2^-126, as 0).
  void (*rgbe_to_rgbx)(const uint8_t* rgbe, uint8_t* rgbx, int count, const ToneKernelParams& p,
                       const RgbeToFloatParams& decode);
  // Two rows of `count` float RGB pixels to two Y rows and one row each of U and V
  // ((count + 1) / 2 samples), as libjpeg converts and downsamples (JFIF YCbCr, 2x2 mean
  // with biases 1, 2, 1, 2, ...). `scratch` holds count + 1 ints (the packed Cb and Cr sums).
  void (*float_to_yuv420)(const float* row0, const float* row1, uint8_t* y0, uint8_t* y1,
                          uint8_t* u, uint8_t* v, int count, const ToneKernelParams& p,
                          int32_t* scratch);
  // The same from two rows of RGBE pixels, decoded as rgbe_to_rgbx decodes them.
  void (*rgbe_to_yuv420)(const uint8_t* row0, const uint8_t* row1, uint8_t* y0, uint8_t* y1,
                         uint8_t* u, uint8_t* v, int count, const ToneKernelParams& p,
                         const RgbeToFloatParams& decode, int32_t* scratch);
  // `count` linear values, clamped to [0, 1] (NaN as 0), to 8-bit sRGB codes as the mappers
  // encode them (the encode alone, for its tests and benchmarks).
  void (*encode_srgb8)(const float* linear, uint8_t* codes, int count, SrgbQuality q);
  // Whether the fast method gives the exact method's codes (where that is the faster: SSE2).
  bool fast_is_exact = false;
};

const ToneKernels& tone_kernels(KernelIsa isa);

// The correctly rounded 8-bit sRGB code of linear c in [0, 1], in double.
int srgb8_exact(float c);

// The exact method's table: for c in [2^-13, 1], bin k = (bits(c) - bits(2^-13)) >> 15 (256
// bins per octave) holds one more than the code at the bin's start in its high 16 bits and,
// in its low 16, the low 15 bits of the first float of the bin with the next code (0x8000
// when the code does not change inside the bin; it never changes twice). Then, with c
// raised to at least 2^-13 (below it every code is 0, as in the first bin),
//   code = (entry >> 16) - ((bits(c) & 0x7fff) < (entry & 0xffff)),
// which equals srgb8_exact(c) for every float in [0, 1].
constexpr int kSrgbLutBins = 13 * 256 + 1;
constexpr uint32_t kSrgbLutFirstBits = (127u - 13u) << 23;  // 2^-13
const uint32_t* srgb8_lut();

}  // namespace hdrcast
