// The checks every float reader makes of a frame's windows before it reads a pixel: the pixel
// limit, and the size the sequence's first frame set.
#pragma once

#include <cstdint>
#include <string>

#include "image_io/float_image_io.h"

namespace hdrcast {

// 0 if a frame whose display window is display_w x display_h and data window data_w x data_h
// may be read under options; else status_of(ErrorCode::limit or ::size) with the message.
int check_frame_windows(const std::string& path, int64_t display_w, int64_t display_h,
                        int64_t data_w, int64_t data_h, const FloatReadOptions& options,
                        std::string& error);

}  // namespace hdrcast
