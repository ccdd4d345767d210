// OpenEXR frames through OpenEXR's own APIs, read on OpenEXR's chunk threads: 2.3 to 5 times
// faster than the same read through OpenImageIO 2.4 (`hdrcast bench decode F.exr`). Part of the
// OpenEXR module (openexr_module.h).
#pragma once

#include <string>

#include "base/image.h"
#include "image_io/float_image_io.h"

namespace hdrcast {

// As OpenImageIoModule::read: 0, or status_of(code) with a one-line message naming the file.
int read_exr_frame(const std::string& path, const FloatReadOptions& options, FloatImage& out,
                   FloatFrameInfo& info, std::string& error);

}  // namespace hdrcast
