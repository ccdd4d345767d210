// Decodes Radiance RGBE pictures to RGBE bytes or float RGB, in display orientation.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "base/image.h"
#include "rgbe/header.h"
#include "rgbe/kernels.h"
#include "rgbe/rle_loop_choice.h"

namespace hdrcast {

// How mantissa and exponent bytes become linear values (docs/SPEC.md §7).
enum class RgbeConvention {
  radiance,  // (m + 0.5) / 256 * 2^(E-128): Radiance's colr_color, the default
  rgbe,      // m / 256 * 2^(E-128): rgbe.c, stb_image, OpenImageIO
};
std::string_view to_string(RgbeConvention c);

struct FloatDecodeOptions {
  RgbeConvention convention = RgbeConvention::radiance;
  bool raw = false;  // keep file values: do not divide out EXPOSURE and COLORCORR
};

// How the scanlines of a file were encoded (Radiance decides per scanline).
struct ScanlineCounts {
  int rle = 0;      // new run-length encoding
  int flat = 0;     // 4 bytes a pixel
  int old_rle = 0;  // flat with old-style (1, 1, 1, n) repeat pixels
  // Flat scanlines whose (1, 1, 1, n) pixels were read as pixels, not repeats: the scanline
  // cannot be old RLE (see RgbeDecoder), as written by tools that never escape them.
  int literal_markers = 0;
  size_t trailing_bytes = 0;  // bytes after the last scanline
};

// The parameters that turn this file's bytes into floats under `options`.
RgbeToFloatParams rgbe_float_params(const RgbeHeader& header, const FloatDecodeOptions& options);

// Converts an already decoded RGBE image (XYZE becomes Rec.709 RGB).
void rgbe_image_to_float(const RgbeImage& in, const RgbeToFloatParams& params,
                         const RgbeKernels& kernels, FloatImage& out);

// Holds the scratch buffers, so decoding frame after frame allocates nothing once warm.
// Not thread-safe; use one decoder per thread.
//
// Flat scanlines and (1, 1, 1, n) pixels: Radiance reads such a pixel as an old-RLE repeat of
// the pixel before it, n << 8k times for the k-th repeat in a row. Writers that never use old
// RLE store it as a plain (dark) pixel. The decoder reads it as a pixel when old RLE is
// impossible:
// - the scanline data is exactly 4 bytes a pixel for the whole picture (a file with any
//   repeat would be shorter), so every flat scanline is literal; or
// - a marker has nothing to repeat (first pixel) or its repeat passes the end of the
//   scanline, and the file holds 4 bytes a pixel for that scanline from its start: the
//   scanline is read again as literal pixels.
// Both are counted in ScanlineCounts::literal_markers. Otherwise such a marker is an error.
class RgbeDecoder {
 public:
  explicit RgbeDecoder(const RgbeKernels& kernels, DecodeLimits limits = {});

  Result<RgbeHeader> decode(std::span<const uint8_t> file, std::string_view source, RgbeImage& out,
                            ScanlineCounts* counts = nullptr);
  Result<RgbeHeader> decode(std::span<const uint8_t> file, std::string_view source, FloatImage& out,
                            const FloatDecodeOptions& options = {},
                            ScanlineCounts* counts = nullptr);

  // Read `path` into the decoder's file buffer, then decode.
  Result<RgbeHeader> decode_file(const std::string& path, RgbeImage& out,
                                 ScanlineCounts* counts = nullptr);
  Result<RgbeHeader> decode_file(const std::string& path, FloatImage& out,
                                 const FloatDecodeOptions& options = {},
                                 ScanlineCounts* counts = nullptr);

  const RgbeKernels& kernels() const { return kernels_; }
  const DecodeLimits& limits() const { return limits_; }
  void set_limits(const DecodeLimits& limits) { limits_ = limits; }
  // The largest file that could hold a picture within the limits.
  size_t max_file_bytes() const;

 private:
  // Where a decoded scanline goes, and what happens to it after.
  enum class Target { rgbe, float_rgb };
  Result<RgbeHeader> decode_impl(std::span<const uint8_t> file, std::string_view source,
                                 Target target, RgbeImage* rgbe_out, FloatImage* float_out,
                                 const FloatDecodeOptions& options, ScanlineCounts* counts);
  Result<void> decode_scanline(const uint8_t*& pos, const uint8_t* begin, const uint8_t* end,
                               std::string_view source, int j, int length, uint8_t* line,
                               bool markers_are_pixels, bool streaming, ScanlineCounts& counts);
  Result<void> decode_flat(const uint8_t*& pos, const uint8_t* begin, const uint8_t* end,
                           std::string_view source, int j, int length, uint8_t* line,
                           bool markers_are_pixels, ScanlineCounts& counts);
  Result<void> decode_old_rle(const uint8_t*& pos, const uint8_t* begin, const uint8_t* end,
                              std::string_view source, int j, int length, uint8_t* line,
                              ScanlineCounts& counts);

  const RgbeKernels& kernels_;
  DecodeLimits limits_;
  FrameBytes file_buffer_;
  std::vector<uint8_t> planes_;  // four channel planes of one RLE scanline, with slack
  std::vector<uint8_t> line_;    // one interleaved scanline
  RgbeImage file_order_;         // whole picture in file order, for X-first orientations
  RleLoopChoice rle_loops_;      // which RLE loop each channel runs
};

}  // namespace hdrcast
