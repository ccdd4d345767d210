// Scanline OpenEXR parts that are uncompressed, RLE, ZIPS, ZIP or PIZ, read chunk by chunk
// through OpenEXR's core (C) API on OpenEXR's chunk threads, with libdeflate's inflate for ZIP
// (1.6 times faster than OpenEXR 3.1's zlib on a 1080p half frame) and our own PIZ decoder
// (piz_decode.h). The other compressions, tiled parts and luminance/chroma stay with OpenEXR's
// C++ API (exr_frame_reader.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/kernel_isa.h"

namespace hdrcast {

// No frame is wider or taller: OpenEXR sizes its line buffers from the header's data window,
// so a forged width is refused before a buffer is made.
constexpr int kMaxExrSide = 1 << 17;

// The most a chunk thread keeps of each of its buffers from one chunk to the next: a larger one
// goes back to the allocator, so a thread keeps a few of them whatever frames it has read (a 4K
// float RGBA chunk of 16 lines is 1 MB).
constexpr size_t kMaxKeptChunkBytes = size_t(4) << 20;

// Where the chunks go: the data window, and `deliver`, called (from the chunk threads, several
// at once) with each chunk's rows [y, y + rows) as samples of the names in their order,
// interleaved, each half (2 bytes) or float (4 bytes), `width` pixels a row.
struct ChunkTarget {
  int x = 0, y = 0, width = 0, height = 0;
  bool half = true;
  KernelIsa kernel = KernelIsa::sse2;  // of ZIP's byte steps (zip_reconstruct.h)
  std::function<void(int y, int rows, const uint8_t* samples)> deliver;
};

// Reads `names` of part `part` of `path` to `target`; false with a one-line message naming the
// file and what is wrong, and the reason it counts under (truncated, corrupt, limit, io or
// format); some rows may have been delivered by then.
bool read_scanline_chunks(const std::string& path, int part, const std::vector<std::string>& names,
                          const ChunkTarget& target, std::string& error, ErrorCode& reason);

}  // namespace hdrcast
