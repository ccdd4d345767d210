// OpenEXR frames through OpenEXR's own API (Imf), read with OpenEXR's chunk threads: 2 to 3
// times faster than the same read through OpenImageIO, which converts half to float by table
// on one thread. Part of the OpenImageIO module, which links OpenEXR.
#pragma once

#include <string>

#include "base/image.h"
#include "image_io/float_image_io.h"

namespace hdrcast {

// As OpenImageIoModule::read: 0, or status_of(code) with a one-line message naming the file.
int read_exr_frame(const std::string& path, const FloatReadOptions& options, FloatImage& out,
                   FloatFrameInfo& info, std::string& error);

}  // namespace hdrcast
