// Channel thumbnails: a JPEG made smaller with TurboJPEG's scaled decode (DCT scaling, no
// resampling pass) and encoded again.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/error.h"

namespace hdrcast {

// The picture at the largest scale TurboJPEG offers (1/8 to 1) whose width is at most
// `max_width`, as a JPEG of `quality`. A picture already that narrow is copied.
Result<std::vector<uint8_t>> shrink_jpeg(std::span<const uint8_t> jpeg, int max_width,
                                         int quality = 75);

}  // namespace hdrcast
