// What a viewer may read of an error: the message with every file path cut to its last name,
// so that an answer never shows where the library lives (the log keeps the whole message).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hdrcast {

// "/srv/lib/shot/0003.hdr: scanline 17 ..." -> "0003.hdr: scanline 17 ...". Each of `known`
// (folders, which may hold spaces) is cut first wherever it starts a path; then any other path,
// a run of characters with a '/' in it ending at white space, a quote, a bracket, ':' or ',',
// keeps its last name.
std::string without_folders(std::string_view message, const std::vector<std::string>& known = {});

}  // namespace hdrcast
