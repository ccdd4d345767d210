// OpenEXR's PIZ compression undone for one chunk: the bitmap of the 16-bit values the chunk
// uses, the Huffman block (piz_huffman.h), the wavelet of each channel (piz_wavelet.h), and the
// values back through the bitmap's table, rearranged line by line as an uncompressed chunk
// holds them. Checked against OpenEXR's own decoder bit for bit on every kind of file.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// One channel of the chunk, in the file's channel order.
struct PizChannel {
  int width = 0;             // samples a line
  int height = 0;            // lines of this channel in the chunk
  int bytes_per_sample = 2;  // 2 (half) or 4 (float, uint)
  int y_sampling = 1;        // a line every y_sampling lines of the part
  // Where undo_piz places this channel's samples when it is given no `out`: line y of the chunk
  // at place + y * line_stride, a sample every pixel_stride bytes; null: not placed.
  uint8_t* place = nullptr;
  int pixel_stride = 0, line_stride = 0;
};

// `packed` (`size` bytes) into `out` (`out_size` bytes), the chunk's `lines` lines from
// `start_y`; with `out` null, each channel's samples at its `place` instead (every channel's
// y_sampling 1), which saves a pass over the chunk. False with `why` set (a static string) for a
// chunk that does not decode to exactly `out_size` bytes; the output may hold part of the chunk
// then.
bool undo_piz(const uint8_t* packed, size_t size, const PizChannel* channels, int channel_count,
              int start_y, int lines, uint8_t* out, size_t out_size, KernelIsa isa,
              const char** why);

// A chunk for undo_piz and undo_two_piz: undo_piz's arguments, and what it returns.
struct PizChunk {
  const uint8_t* packed = nullptr;
  size_t size = 0;
  const PizChannel* channels = nullptr;
  int channel_count = 0;
  int start_y = 0, lines = 0;
  uint8_t* out = nullptr;
  size_t out_size = 0;
  bool ok = false;
  const char* why = nullptr;
};

// undo_piz with its arguments and result in `c`.
void undo_piz(PizChunk& c, KernelIsa isa);

// Two chunks, each as undo_piz would, their Huffman blocks decoded side by side
// (decode_two_piz_huffman): a Huffman decoder waits on each look-up for the one before, and two
// chains of look-ups keep the CPU busier.
void undo_two_piz(PizChunk& a, PizChunk& b, KernelIsa isa);

}  // namespace hdrcast
