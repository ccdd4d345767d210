// The OpenEXR header walk of exr_header_walk.h, over memory or a file.
#include "base/exr_header_walk.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>

namespace hdrcast {
namespace {

constexpr uint32_t kMagic = 20000630u;       // 76 2f 31 01
constexpr uint32_t kMultiPartFlag = 0x1000;  // version field, bit 12
constexpr size_t kMaxNameBytes = 256;        // names and types are at most 255 bytes and a zero

class FileBytes final : public ExrBytes {
 public:
  FileBytes(std::FILE* f, uint64_t size) : f_(f), size_(size) {}
  uint64_t size() const override { return size_; }
  size_t read(uint64_t at, void* to, size_t n) override {
    if (at >= size_ || std::fseek(f_, long(at), SEEK_SET) != 0) return 0;
    return std::fread(to, 1, n, f_);
  }

 private:
  std::FILE* f_;
  uint64_t size_;
};

// A zero-ended name at `at` into out, and where the next field starts; false if the bytes end
// first or it is longer than a name may be.
bool read_name(ExrBytes& bytes, uint64_t& at, std::string& out) {
  char buffer[kMaxNameBytes];
  const size_t got = bytes.read(at, buffer, sizeof buffer);
  const char* end = static_cast<const char*>(std::memchr(buffer, 0, got));
  if (!end) return false;
  out.assign(buffer, size_t(end - buffer));
  at += out.size() + 1;
  return true;
}

bool read_u32(ExrBytes& bytes, uint64_t& at, uint32_t& out) {
  uint8_t b[4];
  if (bytes.read(at, b, 4) != 4) return false;
  out = uint32_t(exr_int32_at(b));
  at += 4;
  return true;
}

}  // namespace

size_t ExrMemoryBytes::read(uint64_t at, void* to, size_t n) {
  if (at >= bytes_.size()) return 0;
  const size_t count = std::min<uint64_t>(n, bytes_.size() - at);
  std::memcpy(to, bytes_.data() + at, count);
  return count;
}

int32_t exr_int32_at(const uint8_t* b) {
  return int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                 uint32_t(b[3]) << 24);
}

std::string walk_exr_headers(ExrBytes& bytes,
                             const std::function<bool(const ExrAttribute&)>& visit) {
  uint64_t at = 0;
  uint32_t magic = 0, version = 0;
  if (!read_u32(bytes, at, magic) || !read_u32(bytes, at, version) || magic != kMagic)
    return "not an OpenEXR file (its first four bytes are not 76 2f 31 01)";
  const bool multi_part = version & kMultiPartFlag;
  ExrAttribute a;
  for (a.header = 0;; ++a.header) {
    int attributes = 0;
    for (;; ++attributes) {
      if (!read_name(bytes, at, a.name))
        return fmt::format("header {} ends before its attributes do", a.header);
      if (a.name.empty()) break;
      if (!read_name(bytes, at, a.type) || !read_u32(bytes, at, a.size))
        return fmt::format("header {}: attribute '{}' ends early", a.header, a.name);
      if (a.size > uint32_t(INT32_MAX) || a.size > bytes.size() - at)
        return fmt::format(
            "header {}: attribute '{}' ({}) declares {} bytes, past the end of the {}-byte file",
            a.header, a.name, a.type, a.size, bytes.size());
      a.value_at = at;
      if (visit && !visit(a)) return "";
      at += a.size;
    }
    // A single-part file has one header; a multi-part file's list ends with an empty header.
    if (!multi_part || attributes == 0) return "";
  }
}

std::string walk_exr_file_headers(const std::string& path,
                                  const std::function<bool(const ExrAttribute&)>& visit) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f || std::fseek(f.get(), 0, SEEK_END) != 0) return "cannot be opened";
  const long size = std::ftell(f.get());
  if (size < 0) return "cannot be opened";
  FileBytes bytes(f.get(), uint64_t(size));
  return walk_exr_headers(bytes, visit);
}

}  // namespace hdrcast
