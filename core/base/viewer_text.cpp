// without_folders: a scan over the words of a message.
#include "base/viewer_text.h"

namespace hdrcast {
namespace {

bool ends_word(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '"' || c == '\'' || c == '(' || c == ')' ||
         c == '[' || c == ']' || c == ':' || c == ',';
}

}  // namespace

std::string without_folders(std::string_view original, const std::vector<std::string>& known) {
  std::string cut(original);
  for (std::string folder : known) {
    while (folder.size() > 1 && folder.back() == '/') folder.pop_back();
    if (folder.empty() || folder == "." || folder == "/") continue;
    folder += '/';
    for (size_t at; (at = cut.find(folder)) != std::string::npos;) cut.erase(at, folder.size());
  }
  const std::string_view message = cut;
  std::string out;
  out.reserve(message.size());
  size_t i = 0;
  while (i < message.size()) {
    if (ends_word(message[i])) {
      out += message[i++];
      continue;
    }
    size_t end = i;
    while (end < message.size() && !ends_word(message[end])) ++end;
    const std::string_view word = message.substr(i, end - i);
    const size_t slash = word.find_last_of('/');
    // A path: its last name; a bare folder path ("dir/") keeps nothing but the slash.
    out += slash == std::string_view::npos ? word : word.substr(slash + 1);
    if (slash != std::string_view::npos && slash + 1 == word.size()) out += '/';
    i = end;
  }
  return out;
}

}  // namespace hdrcast
