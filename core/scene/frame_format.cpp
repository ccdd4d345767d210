// Frame formats by extension, and a folder's frames of one format.
#include "scene/frame_format.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <map>

#include "base/exr_header_walk.h"
#include "base/file_extension.h"

namespace hdrcast {

std::string_view to_string(FrameFormat f) {
  switch (f) {
    case FrameFormat::rgbe:
      return "RGBE";
    case FrameFormat::openexr:
      return "OpenEXR";
    case FrameFormat::pfm:
      return "PFM";
    case FrameFormat::tiff:
      return "TIFF";
  }
  return "?";
}

std::optional<FrameFormat> frame_format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".hdr") return FrameFormat::rgbe;
  if (ext == ".exr") return FrameFormat::openexr;
  if (ext == ".pfm") return FrameFormat::pfm;
  if (ext == ".tif" || ext == ".tiff") return FrameFormat::tiff;
  return std::nullopt;
}

bool is_eight_bit_picture(const std::string& path) {
  static constexpr std::array<std::string_view, 7> kEightBit = {".png", ".jpg",  ".jpeg", ".bmp",
                                                                ".gif", ".webp", ".tga"};
  const std::string ext = lower_extension(path);
  return std::find(kEightBit.begin(), kEightBit.end(), ext) != kEightBit.end();
}

std::string not_a_frame_message(const std::string& path) {
  if (is_eight_bit_picture(path))
    return fmt::format(
        "{}: a {} file holds an 8-bit picture; frames are HDR: .hdr (RGBE), .exr "
        "(OpenEXR), .pfm or float .tif",
        path, lower_extension(path));
  return fmt::format("{}: not a frame format (frames are .hdr, .exr, .pfm or float .tif)", path);
}

std::optional<std::pair<int, int>> exr_display_size(const std::vector<uint8_t>& head) {
  ExrMemoryBytes bytes(head);
  std::optional<std::pair<int, int>> size;
  walk_exr_headers(bytes, [&](const ExrAttribute& a) {
    if (a.name != "displayWindow") return true;
    if (a.type == "box2i" && a.size == 16) {
      const uint8_t* v = head.data() + a.value_at;
      const int64_t w = int64_t(exr_int32_at(v + 8)) - exr_int32_at(v) + 1;
      const int64_t h = int64_t(exr_int32_at(v + 12)) - exr_int32_at(v + 4) + 1;
      if (w > 0 && h > 0 && w <= INT32_MAX && h <= INT32_MAX) size = std::pair{int(w), int(h)};
    }
    return false;
  });
  return size;
}

Result<std::vector<std::string>> frame_files_of_folder(const std::string& folder) {
  namespace fs = std::filesystem;
  std::map<FrameFormat, std::vector<std::string>> by_format;
  std::string eight_bit;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string path = it->path().string();
    if (const auto f = frame_format_of(path))
      by_format[*f].push_back(path);
    else if (eight_bit.empty() && is_eight_bit_picture(path))
      eight_bit = path;
  }
  if (by_format.size() > 1) {
    const auto first = by_format.begin(), second = std::next(first);
    return Error{
        ErrorCode::usage,
        fmt::format("{}: the folder mixes {} frames ({}) and {} frames ({}): a sequence "
                    "is frames of one format",
                    folder, to_string(first->first),
                    fs::path(first->second.front()).filename().string(), to_string(second->first),
                    fs::path(second->second.front()).filename().string())};
  }
  if (by_format.empty()) {
    if (!eight_bit.empty()) return Error{ErrorCode::usage, not_a_frame_message(eight_bit)};
    return std::vector<std::string>{};
  }
  std::vector<std::string> files = std::move(by_format.begin()->second);
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace hdrcast
