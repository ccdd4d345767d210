// The header walk of exr_header_check.h: magic, version, then per header the attributes (name,
// type, each ending in a zero byte; a 32-bit little-endian size; the value) up to an empty name.
#include "image_io/exr_header_check.h"

#include <fmt/format.h>

#include <cstdint>
#include <cstdio>
#include <memory>

namespace hdrcast {
namespace {

constexpr uint32_t kMultiPartFlag = 0x1000;  // version field, bit 12
constexpr int kMaxNameBytes = 256;           // names and types are at most 255 bytes

// A zero-ended string of at most kMaxNameBytes; false at the end of the file or if longer.
bool read_name(std::FILE* f, std::string& out) {
  out.clear();
  for (int i = 0; i < kMaxNameBytes; ++i) {
    const int c = std::fgetc(f);
    if (c == EOF) return false;
    if (c == 0) return true;
    out.push_back(char(c));
  }
  return false;
}

bool read_u32(std::FILE* f, uint32_t& out) {
  unsigned char b[4];
  if (std::fread(b, 1, 4, f) != 4) return false;
  out = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
  return true;
}

}  // namespace

bool exr_attributes_fit(const std::string& path, std::string& why) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f || std::fseek(f.get(), 0, SEEK_END) != 0) {
    why = "cannot be opened";
    return false;
  }
  const long file_size = std::ftell(f.get());
  std::rewind(f.get());
  uint32_t magic = 0, version = 0;
  if (!read_u32(f.get(), magic) || !read_u32(f.get(), version) || magic != 20000630u) {
    why = "not an OpenEXR file (its first four bytes are not 76 2f 31 01)";
    return false;
  }
  const bool multi_part = version & kMultiPartFlag;
  for (int header = 0;; ++header) {
    std::string name, type;
    int attributes = 0;
    for (;; ++attributes) {
      if (!read_name(f.get(), name)) {
        why = fmt::format("header {} ends before its attributes do", header);
        return false;
      }
      if (name.empty()) break;
      uint32_t size = 0;
      if (!read_name(f.get(), type) || !read_u32(f.get(), size)) {
        why = fmt::format("header {}: attribute '{}' ends early", header, name);
        return false;
      }
      const long at = std::ftell(f.get());
      if (size > uint32_t(INT32_MAX) || long(size) > file_size - at) {
        why = fmt::format(
            "header {}: attribute '{}' ({}) declares {} bytes, past the end of the "
            "{}-byte file",
            header, name, type, size, file_size);
        return false;
      }
      if (std::fseek(f.get(), long(size), SEEK_CUR) != 0) {
        why = fmt::format("header {}: attribute '{}' cannot be skipped", header, name);
        return false;
      }
    }
    // A single-part file has one header; a multi-part file's list ends with an empty header.
    if (!multi_part || attributes == 0) return true;
  }
}

}  // namespace hdrcast
