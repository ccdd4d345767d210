// Peer decoders measured beside ours in `hdrcast bench decode`: stb_image and OpenImageIO.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/image.h"

namespace hdrcast {

// stb_image's stbi_loadf_from_memory with 3 channels. Its allocations reuse one block, so
// repeated calls do not pay for fresh pages (the peer's best case). With `copy_out` the
// result is copied there (outside any timing). Returns false if stb_image refuses the file.
bool stb_image_decode(const uint8_t* data, size_t size, FloatImage* copy_out);

}  // namespace hdrcast
