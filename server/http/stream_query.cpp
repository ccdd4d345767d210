// parse_stream_query: std::from_chars over the whole value, then the range.
#include "http/stream_query.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "pipeline/renditions.h"

namespace hdrcast {
namespace {

template <class T>
bool parse_whole(std::string_view text, T& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc{} && ptr == end && !text.empty();
}

// At most 40 characters of a client's value in a message, printable ones only.
std::string quoted(std::string_view v) {
  std::string out;
  for (char c : v.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

}  // namespace

Result<StreamQuery> parse_stream_query(std::optional<std::string_view> fps,
                                       std::optional<std::string_view> width,
                                       std::optional<std::string_view> hdr) {
  StreamQuery q;
  if (fps) {
    double v = 0;
    if (!parse_whole(*fps, v) || !std::isfinite(v) || v < kMinStreamFps || v > kMaxStreamFps)
      return Error{ErrorCode::usage,
                   fmt::format("'fps' must be a number of frames a second from {} to {}, not '{}'",
                               kMinStreamFps, kMaxStreamFps, quoted(*fps))};
    q.fps = v;
  }
  if (width) {
    int v = 0;
    if (!parse_whole(*width, v) || v < kMinRenditionWidth || v > kMaxRenditionWidth)
      return Error{ErrorCode::usage,
                   fmt::format("'width' must be a whole number of pixels from {} to {}, not '{}'",
                               kMinRenditionWidth, kMaxRenditionWidth, quoted(*width))};
    q.width = v;
  }
  if (hdr) {
    if (*hdr != "0" && *hdr != "1")
      return Error{ErrorCode::usage,
                   fmt::format("'hdr' must be 1 (Ultra HDR JPEGs: the SDR picture with a gain "
                               "map) or 0, not '{}'",
                               quoted(*hdr))};
    q.hdr = *hdr == "1";
  }
  return q;
}

}  // namespace hdrcast
