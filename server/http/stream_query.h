// What a client may ask of a stream or snapshot in its query: `?fps=N` (at most N frames a
// second to it), `?width=W` (a smaller rendition) and `?hdr=1` (Ultra HDR JPEGs: the SDR
// picture with a gain map), checked strictly so a typo gets a 400 that says what was expected
// rather than a stream it did not ask for.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "base/error.h"

namespace hdrcast {

constexpr double kMinStreamFps = 0.1, kMaxStreamFps = 240;
constexpr int kMaxRenditionWidth = 8192;

struct StreamQuery {
  double fps = 0;  // 0: every new frame
  int width = 0;   // 0: the full frame
  bool hdr = false;
};

// From the values of `fps`, `width` and `hdr` (absent: not given). An error names the
// parameter, the value and what it must be.
Result<StreamQuery> parse_stream_query(std::optional<std::string_view> fps,
                                       std::optional<std::string_view> width,
                                       std::optional<std::string_view> hdr = std::nullopt);

}  // namespace hdrcast
