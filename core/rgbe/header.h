// The Radiance picture header: signature, variables, resolution line, and the limits that guard
// decoding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "base/error.h"
#include "base/image.h"
#include "rgbe/orientation.h"

namespace hdrcast {

// Guards against decompression bombs and absurd sizes; checked before anything is allocated.
struct DecodeLimits {
  int max_width = 32768;
  int max_height = 32768;
  uint64_t max_pixels = uint64_t(1) << 28;
  // Nonzero: pictures of exactly this size only (a sequence's), refused with ErrorCode::size.
  int width = 0, height = 0;
};

constexpr size_t kMaxHeaderLineBytes = 2048;
constexpr size_t kMaxHeaderBytes = 64 * 1024;

// Radiance's default primaries and white point (rx ry gx gy bx by wx wy).
constexpr std::array<double, 8> kRadiancePrimaries = {0.640, 0.330, 0.290, 0.600,
                                                      0.150, 0.060, 0.333, 0.333};

struct RgbeHeader {
  std::string program;  // the text after "#?", e.g. "RADIANCE"
  PixelFormat format = PixelFormat::rgbe;
  bool format_given = false;
  double exposure = 1.0;  // product of every EXPOSURE line
  int exposure_lines = 0;
  std::array<double, 3> color_correction = {1.0, 1.0, 1.0};  // product of COLORCORR lines
  std::array<double, 8> primaries = kRadiancePrimaries;
  bool primaries_given = false;
  double pixel_aspect = 1.0;
  std::optional<double> gamma;
  std::string software;
  Orientation orientation;
  int width = 0;           // display width
  int height = 0;          // display height
  size_t data_offset = 0;  // first byte of the first scanline

  int scanline_count() const { return orientation.y_first ? height : width; }
  int scanline_length() const { return orientation.y_first ? width : height; }
};

// Parses the header and resolution line at the start of `file`. `source` names the file in
// error messages.
Result<RgbeHeader> parse_rgbe_header(std::span<const uint8_t> file, std::string_view source,
                                     const DecodeLimits& limits = {});

}  // namespace hdrcast
