// The gain map of a tone-mapped frame: per block of the frame, log2 of the HDR rendition's
// luminance over the SDR picture's, scaled into the metadata's [min, max] and raised to its
// gamma, 8 bits. The HDR rendition is the frame at the tone map's exposure, relative to SDR
// white (Ls = e L): what the SDR curve compressed, the boost gives back, up to a display's
// headroom. The curve keeps hue (every channel scaled by Ld / L), so one channel suffices.
#pragma once

#include <cstdint>
#include <vector>

#include "base/image.h"
#include "base/row_runner.h"
#include "gain_map/gain_map_metadata.h"
#include "rgbe/kernels.h"
#include "tonemap/kernels.h"

namespace hdrcast {

struct GainMapSettings {
  int scale = 4;             // one gain map value per scale x scale block of the frame
  double max_stops = 6;      // the largest boost written (and the largest capacity), stops
  double gamma = 1;          // the metadata's Gamma
  double offset = 1.0 / 64;  // OffsetSDR and OffsetHDR
};
constexpr int kMaxGainMapScale = 16;
constexpr double kMaxGainMapStops = 16;

// Settings make_gain_map accepts: scale 1 to 16, max_stops 1/64 to 16, gamma 0.1 to 10,
// offset 1e-6 to 1 (an error names the field and its range).
Result<void> check_gain_map_settings(const GainMapSettings& s);

// One worker's rows: a row's luminance and decoded pixels, and the products of boosts (as
// mantissa and exponent) and the brightest pixel of each column of its block row.
struct GainMapScratch {
  std::vector<double> row_luminance, column_mantissa, column_peak;
  std::vector<int64_t> column_exponent;
  std::vector<float> row_rgb;
};

struct GainMap {
  int width = 0, height = 0;    // ceil(frame / scale)
  std::vector<uint8_t> values;  // width * height, row by row
  GainMapMetadata metadata;
  double peak_log2 = 0;  // log2 of the frame's brightest HDR luminance over SDR white
  // Scratch kept from frame to frame (a frame of the same size allocates nothing): each
  // block's product of boosts as mantissa and exponent, and each worker's.
  std::vector<double> block_mantissa;
  std::vector<int64_t> block_exponent;
  std::vector<GainMapScratch> scratch;
};

// The SDR display luminance the tone curve gives a luminance Ls (before the sRGB encode and
// the per-channel clamp), as the kernels compute it.
double sdr_luminance(double ls, const ToneKernelParams& tone);

// The gain map of `frame` (scene-linear RGB) for the SDR picture made with `tone`. The range
// follows the frame: min and max are the smallest and largest block boost (max at most
// settings.max_stops), the capacity runs from 0 to the frame's peak over SDR white (at least
// 1/64 stop, at most max_stops), so a display shows no more headroom than the frame has.
// A block's boost is the mean of its pixels' log2 boosts, taken as the log of their product
// (one logarithm a block, not one a pixel). `settings` must pass check_gain_map_settings.
// `rows`, when given, shares the block rows among its workers (the same map).
void make_gain_map(const FloatImage& frame, const ToneKernelParams& tone,
                   const GainMapSettings& settings, GainMap& out, RowRunner* rows = nullptr);
// The same from RGBE bytes, decoded a row at a time as rgbe_image_to_float decodes them (the
// tone map's frames when the pipeline keeps RGBE): the same map as from the decoded frame.
void make_gain_map(const RgbeImage& frame, const RgbeToFloatParams& decode,
                   const RgbeKernels& kernels, const ToneKernelParams& tone,
                   const GainMapSettings& settings, GainMap& out, RowRunner* rows = nullptr);

// The HDR rendition back from linear SDR RGB (each channel in [0, 1], as a decoder has it from
// the primary image) and a gain map of any size (sampled bilinearly, as browsers do), at the
// weight a display of `headroom_log2` stops gives (Adobe's formula): linear RGB relative to
// SDR white.
void apply_gain_map(const FloatImage& sdr_linear, const std::vector<uint8_t>& values, int map_width,
                    int map_height, const GainMapMetadata& m, double headroom_log2,
                    FloatImage& out);

}  // namespace hdrcast
