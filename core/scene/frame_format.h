// The file formats a frame may be in, told by the file's extension: Radiance RGBE (.hdr), read
// by hdrcast's own SIMD decoder, and the float formats read through OpenImageIO (OpenEXR .exr,
// PFM .pfm, TIFF .tif/.tiff). 8-bit picture formats are named so that they are refused by name.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "base/error.h"

namespace hdrcast {

enum class FrameFormat { rgbe, openexr, pfm, tiff };
std::string_view to_string(FrameFormat f);  // "RGBE", "OpenEXR", "PFM", "TIFF"

// The format of a frame file by its extension (any case); none for any other file.
std::optional<FrameFormat> frame_format_of(const std::string& path);
// A picture format that holds 8-bit pixels (.png, .jpg, .jpeg, .bmp, .gif, .webp, .tga).
bool is_eight_bit_picture(const std::string& path);
// Why `path` cannot be a frame, when it is an 8-bit picture or of no frame format.
std::string not_a_frame_message(const std::string& path);

// The display size of an OpenEXR file from its header (the first part's displayWindow), read
// from `head` (the file's first bytes); none if the header is not whole there or is not EXR.
std::optional<std::pair<int, int>> exr_display_size(const std::vector<uint8_t>& head);

// Of a folder's files, those of its one frame format, sorted; an error naming both formats
// when it mixes two, and one that says so when it holds 8-bit pictures and no frame. Empty,
// with no error, when it holds neither.
Result<std::vector<std::string>> frame_files_of_folder(const std::string& folder);

}  // namespace hdrcast
