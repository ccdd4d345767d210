// RFC 4648 base64, for comparing a Basic Authorization header.
#include "http/basic_auth.h"

#include <algorithm>
#include <cstdint>

namespace hdrcast {

std::string base64(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v =
        uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const uint32_t v =
        uint32_t(uint8_t(in[i])) << 16 | (two ? uint32_t(uint8_t(in[i + 1])) << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace hdrcast

namespace hdrcast {

bool authorization_matches(std::string_view header, std::string_view credentials) {
  auto skip_spaces = [&header] {
    while (!header.empty() && (header.front() == ' ' || header.front() == '\t'))
      header.remove_prefix(1);
  };
  skip_spaces();
  constexpr std::string_view kScheme = "basic";
  if (header.size() <= kScheme.size()) return false;
  for (size_t i = 0; i < kScheme.size(); ++i)
    if ((header[i] | 0x20) != kScheme[i]) return false;
  header.remove_prefix(kScheme.size());
  if (header.front() != ' ' && header.front() != '\t') return false;
  skip_spaces();
  while (!header.empty() && (header.back() == ' ' || header.back() == '\t'))
    header.remove_suffix(1);
  // Every byte of the longer is looked at, whatever differs first.
  unsigned diff = header.size() == credentials.size() ? 0 : 1;
  const size_t n = std::max(header.size(), credentials.size());
  for (size_t i = 0; i < n; ++i) {
    const unsigned char a = i < header.size() ? header[i] : 0;
    const unsigned char b = i < credentials.size() ? credentials[i] : 0;
    diff |= unsigned(a ^ b);
  }
  return diff == 0;
}

}  // namespace hdrcast
