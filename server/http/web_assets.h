// The web page's files, built into the executable (generated from web/ by cmake/embed_files.cmake).
#pragma once

#include <string_view>

namespace hdrcast {

struct WebAsset {
  std::string_view name;          // e.g. "index.html"
  std::string_view content_type;  // e.g. "text/html; charset=utf-8"
  std::string_view body;
};

// The asset called `name`, or null.
const WebAsset* find_web_asset(std::string_view name);

}  // namespace hdrcast
