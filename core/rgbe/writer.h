// Writes Radiance pictures: header, resolution line in any orientation, RLE as Radiance writes it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/image.h"
#include "rgbe/orientation.h"

namespace hdrcast {

struct RgbeWriteOptions {
  Orientation orientation;
  std::optional<double> exposure;  // writes an EXPOSURE line (file values = true values * it)
  bool force_flat = false;         // flat scanlines even where RLE is possible
  // Flat scanlines: rewrite pixels a reader would misread (below). False writes them as they
  // are, as writers that never use old RLE do (for tests of how such files are read).
  bool escape_flat_markers = true;
  std::string program = "RADIANCE";
  std::string software = "hdrcast";
  std::vector<std::string> extra_header_lines;
};

// Writes `image` (display orientation) as a complete file into `out`. Scanlines of 8 to 32767
// pixels are run-length encoded (runs of 4..127, literals of at most 128), others flat. Flat
// scanlines must not be misread: a (1, 1, 1, E) pixel, which a reader takes for an old-RLE
// repeat, is written as the equal value (2, 2, 2, E-1), and a first pixel (2, 2, b < 128, E),
// which it takes for an RLE header, as (4, 4, 2b, E-1); with E = 1 either becomes black.
void write_rgbe(const RgbeImage& image, const RgbeWriteOptions& options, std::vector<uint8_t>& out);

// Encodes float RGB (times options.exposure when given) and writes it.
void write_rgbe(const FloatImage& image, const RgbeWriteOptions& options,
                std::vector<uint8_t>& out);

Result<void> write_rgbe_file(const std::string& path, const FloatImage& image,
                             const RgbeWriteOptions& options = {});
Result<void> write_rgbe_file(const std::string& path, const RgbeImage& image,
                             const RgbeWriteOptions& options = {});

}  // namespace hdrcast
