// Float images in other formats (.exr, .pfm, .tif, and OpenImageIO's own .hdr reader), through
// OpenImageIO. The one file that includes OpenImageIO headers.
#pragma once

#include <string>

#include "base/error.h"
#include "base/image.h"

namespace hdrcast {

// Reads the first three channels as float RGB (one channel is repeated as grey), reusing
// out's storage.
Result<void> read_float_image(const std::string& path, FloatImage& out);
// Writes float RGB; the extension picks the format (.pfm is written here, the rest by
// OpenImageIO).
Result<void> write_float_image(const std::string& path, const FloatImage& image);
// OpenImageIO's version string, for reports.
std::string openimageio_version();

}  // namespace hdrcast
