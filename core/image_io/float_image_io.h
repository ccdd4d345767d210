// Float images in other formats: .exr by OpenEXR's own API, .pfm, .tif (and OpenImageIO's own
// .hdr reader) through OpenImageIO, each in a module loaded on first use.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "base/error.h"
#include "base/image.h"
#include "base/kernel_isa.h"

namespace hdrcast {

// How a frame in a float format is read.
struct FloatReadOptions {
  // Refused before any pixel is read when the display or data window holds more.
  size_t max_pixels = size_t(1) << 28;
  // Above 0: the size of the sequence's frames; a display window of another size is refused
  // (ErrorCode::size) before any pixel is read.
  int sequence_width = 0, sequence_height = 0;
  // The layer of a multi-layer file (OpenEXR: the channel names' prefix, as Blender's
  // "ViewLayer.Combined"); empty: the unnamed R, G, B, else the first layer with R, G and B,
  // else luminance Y as grey.
  std::string layer;
  // The half-to-float conversion's instruction set (half_to_float.h); unset: HDRCAST_KERNEL,
  // else the best the CPU has.
  std::optional<KernelIsa> kernel;
  // For the benchmarks' baseline: an .exr read by OpenEXR's C++ API alone, with its own
  // decoders, instead of our chunk reader's (exr_chunk_reader.h).
  bool openexr_decoders = false;
};

// What was read, for `info` and the logs.
struct FloatFrameInfo {
  std::string layer;        // the layer read ("" for the unnamed one)
  std::string channels;     // the channel names read, e.g. "R,G,B" or "Y"
  std::string pixel_type;   // of those channels as stored: "half", "float", "uint", ...
  std::string compression;  // as the format names it: "zip", "piz", "dwaa", ... ("" if none)
  int part = 0;             // the part (subimage) read, of `parts`
  int parts = 1;
  bool data_window_placed = false;   // the data window differed from the display window
  bool primaries_converted = false;  // chromaticities other than Rec.709 were converted
  float pixel_aspect = 1.0f;
};

// A frame of a float format (.exr, .pfm, .tif) as float RGB in Rec.709 primaries, the data
// window placed in the display window (black outside), alpha not shown. Reuses out's storage.
Result<void> read_float_frame(const std::string& path, const FloatReadOptions& options,
                              FloatImage& out, FloatFrameInfo* info = nullptr);

// The same frame through OpenImageIO's own reader of the format, for the benchmarks: for .exr,
// the baseline our OpenEXR reader is measured against.
Result<void> read_float_frame_by_openimageio(const std::string& path,
                                             const FloatReadOptions& options, FloatImage& out,
                                             FloatFrameInfo* info = nullptr);

// Reads the first three channels as float RGB (one channel is repeated as grey), reusing
// out's storage.
Result<void> read_float_image(const std::string& path, FloatImage& out);
// A float file's parts (windows, channels and types, compression, tiles, chromaticities, pixel
// aspect), its layers and the channels a frame reads, as a JSON object's text (`hdrcast info`).
Result<std::string> describe_float_file(const std::string& path);
// How a float file is written (the formats that have the choice: OpenEXR, TIFF).
struct FloatWriteOptions {
  bool half = false;        // half channels, else float
  std::string compression;  // as OpenImageIO names it ("zip", "piz", "dwaa", ...); "": its default
};

// Writes float RGB; the extension picks the format (.pfm is written here, the rest by
// OpenImageIO).
Result<void> write_float_image(const std::string& path, const FloatImage& image,
                               const FloatWriteOptions& options = {});
// OpenImageIO's and OpenEXR's version strings, for reports.
std::string openimageio_version();
std::string openexr_version();

}  // namespace hdrcast
