// One walk over an OpenEXR file's headers: the check made before OpenEXR reads a file, and the
// size a library reads from a file's first bytes. The layout: the magic 76 2f 31 01, a
// 32-bit version (bit 12: multi-part), then per header its attributes (name and type, each
// ending in a zero byte; a 32-bit little-endian size; the value) up to an empty name; a
// multi-part file's headers end with an empty header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace hdrcast {

struct ExrAttribute {
  int header = 0;  // the part's header it is in
  std::string name, type;
  uint32_t size = 0;      // of the value, in bytes
  uint64_t value_at = 0;  // the value's offset in the bytes walked
};

// What the walk reads: a file, or a file's first bytes in memory.
class ExrBytes {
 public:
  virtual ~ExrBytes() = default;
  virtual uint64_t size() const = 0;
  // Up to n bytes at `at` into `to`; how many there were.
  virtual size_t read(uint64_t at, void* to, size_t n) = 0;
};

class ExrMemoryBytes final : public ExrBytes {
 public:
  explicit ExrMemoryBytes(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  uint64_t size() const override { return bytes_.size(); }
  size_t read(uint64_t at, void* to, size_t n) override;

 private:
  std::span<const uint8_t> bytes_;
};

// Calls visit(attribute) for each attribute in file order until it returns false. "" if the
// magic is OpenEXR's and every attribute met lies within the bytes, else why not (the header,
// the attribute, its size and the bytes').
std::string walk_exr_headers(ExrBytes& bytes,
                             const std::function<bool(const ExrAttribute&)>& visit);

// The walk over a whole file ("cannot be opened" if it cannot); with no visit, the check that
// every attribute lies within the file, made before OpenEXR's C++ API reads one: that API
// allocates an attribute's declared size before it reads the value, so a 1 KB file that
// declares a 2 GB string attribute took 2 GB (found by the EXR fuzzer, OpenEXR 3.1.5).
std::string walk_exr_file_headers(const std::string& path,
                                  const std::function<bool(const ExrAttribute&)>& visit = {});

// The little-endian 32-bit integer at `bytes`.
int32_t exr_int32_at(const uint8_t* bytes);

}  // namespace hdrcast
