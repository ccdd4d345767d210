// The big-endian integers of the ISO 21496-1 block and the MPF index, appended or read.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace hdrcast::big_endian {

inline void put_u16(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(uint8_t(v >> 8));
  out.push_back(uint8_t(v));
}

inline void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

// At `at` of `b`, which the caller has checked holds the bytes; `big` false: little-endian.
inline uint16_t read_u16(std::span<const uint8_t> b, size_t at, bool big = true) {
  return big ? uint16_t(b[at] << 8 | b[at + 1]) : uint16_t(b[at + 1] << 8 | b[at]);
}

inline uint32_t read_u32(std::span<const uint8_t> b, size_t at, bool big = true) {
  return big ? uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 |
                   b[at + 3]
             : uint32_t(b[at + 3]) << 24 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 1]) << 8 |
                   b[at];
}

}  // namespace hdrcast::big_endian
