// The window checks of frame_window_check.h, one definition for the OpenEXR and OpenImageIO
// modules.
#include "image_io/frame_window_check.h"

#include <fmt/format.h>

#include "image_io/openimageio_module.h"

namespace hdrcast {

int check_frame_windows(const std::string& path, int64_t display_w, int64_t display_h,
                        int64_t data_w, int64_t data_h, const FloatReadOptions& options,
                        std::string& error) {
  if (uint64_t(display_w) * uint64_t(display_h) > options.max_pixels ||
      uint64_t(data_w) * uint64_t(data_h) > options.max_pixels) {
    error = fmt::format("{}: {} x {} pixels (data window {} x {}) is more than the {} allowed",
                        path, display_w, display_h, data_w, data_h, options.max_pixels);
    return status_of(ErrorCode::limit);
  }
  if (options.sequence_width > 0 &&
      (display_w != options.sequence_width || display_h != options.sequence_height)) {
    error = fmt::format("{}: {} x {}, not the {} x {} of the sequence's frames", path, display_w,
                        display_h, options.sequence_width, options.sequence_height);
    return status_of(ErrorCode::size);
  }
  return 0;
}

}  // namespace hdrcast
