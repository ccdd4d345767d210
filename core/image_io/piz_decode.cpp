// One PIZ chunk undone (piz_decode.h), in this thread's kept buffers: the Huffman block decoded
// into planes, a plane per channel (two interleaved for 32-bit samples), the wavelet undone on
// each, and the lines gathered through the bitmap's table into the uncompressed layout.
#include "image_io/piz_decode.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "image_io/exr_chunk_reader.h"
#include "image_io/piz_huffman.h"
#include "image_io/piz_wavelet.h"

namespace hdrcast {
namespace {

constexpr size_t kBitmapBytes = 8192;  // a bit for each 16-bit value

// The table from the values the chunk stores (0 to max_value: the rank of each value the
// bitmap holds) back to the values; zeros past max_value, which no good chunk stores.
struct ValueTable {
  uint16_t value[65536] = {};
  uint32_t filled = 1;  // value[filled..] are zero
};

// This thread's buffers, kept from chunk to chunk, passed to the functions that use them
// (HDRCAST_NOT_SPECIALISED, piz_huffman.h).
struct PizBuffers {
  ValueTable values;
  std::vector<uint16_t> planes;
  std::vector<const uint16_t*> channel_plane;
};

uint16_t load16(const uint8_t* p) {
  return uint16_t(p[0] | p[1] << 8);
}

// Value 0 is always used (the bitmap does not store it), then each value whose bit is set in
// bytes [first, last] of the bitmap, which is `bits`. Returns the largest rank.
uint16_t fill_value_table(const uint8_t* bits, int first, int last, ValueTable& t) {
  uint32_t k = 0;
  t.value[k++] = 0;
  for (int b = first; b <= last; ++b) {
    unsigned byte = bits[b - first];
    if (b == 0) byte &= ~1u;
    while (byte) {
      const int j = __builtin_ctz(byte);
      t.value[k++] = uint16_t(8 * b + j);
      byte &= byte - 1;
    }
  }
  if (t.filled > k) std::fill(t.value + k, t.value + t.filled, uint16_t(0));
  t.filled = k;
  return uint16_t(k - 1);
}

bool fail(const char** why, const char* what) {
  *why = what;
  return false;
}

// Each channel's lines from its plane through the table to its place: 2 bytes a sample, or two
// 16-bit values for a 32-bit one (their order in memory is the file's, little-endian).
bool place_channels(const uint16_t* planes, const PizChannel* channels, int channel_count,
                    int lines, const ValueTable& table, const char** why) {
  const uint16_t* plane = planes;
  for (int c = 0; c < channel_count; ++c) {
    const PizChannel& ch = channels[c];
    const int per = ch.bytes_per_sample / 2;
    const size_t run = size_t(ch.width) * size_t(per);
    if (ch.y_sampling != 1 || ch.height != lines)
      return fail(why, "lines that do not match the channels' heights");
    if (ch.place) {
      for (int y = 0; y < lines; ++y) {
        const uint16_t* from = plane + size_t(y) * run;
        uint8_t* to = ch.place + ptrdiff_t(y) * ch.line_stride;
        if (per == 1) {
          for (int x = 0; x < ch.width; ++x) {
            const uint16_t v = table.value[from[x]];
            std::memcpy(to + ptrdiff_t(x) * ch.pixel_stride, &v, sizeof v);
          }
        } else {
          for (int x = 0; x < ch.width; ++x) {
            const uint16_t v[2] = {table.value[from[2 * x]], table.value[from[2 * x + 1]]};
            std::memcpy(to + ptrdiff_t(x) * ch.pixel_stride, v, sizeof v);
          }
        }
      }
    }
    plane += run * size_t(ch.height);
  }
  return true;
}

// What the first steps found in a chunk: its values' table is in the buffers' `values`, its
// planes' room in `planes`.
struct Prepared {
  uint16_t max_value = 0;
  const uint8_t* huffman = nullptr;
  uint32_t huffman_bytes = 0;
  uint16_t* planes = nullptr;
  size_t values = 0;
};

// The chunk's layout checked, its bitmap read into the table, its Huffman block found and room
// made for its planes.
bool prepare(PizBuffers& buffers, const PizChunk& c, Prepared& p, const char** why) {
  if (c.out_size % 2) return fail(why, "an odd number of bytes for 16-bit values");
  size_t planned = 0;
  for (int k = 0; k < c.channel_count; ++k) {
    const PizChannel& ch = c.channels[k];
    if (ch.width < 0 || ch.height < 0 || (ch.bytes_per_sample != 2 && ch.bytes_per_sample != 4) ||
        ch.y_sampling < 1)
      return fail(why, "a channel PIZ cannot hold");
    planned += size_t(ch.width) * size_t(ch.height) * size_t(ch.bytes_per_sample);
  }
  if (planned != c.out_size) return fail(why, "channels that do not fill the chunk");
  const uint8_t* packed = c.packed;
  if (c.size < 4) return fail(why, "the chunk is shorter than its bitmap's range");
  const int first = load16(packed), last = load16(packed + 2);
  size_t at = 4;
  if (last >= int(kBitmapBytes)) return fail(why, "the bitmap's range is past its 8192 bytes");
  if (first <= last && at + size_t(last - first + 1) > c.size)
    return fail(why, "the bitmap is cut short");
  p.max_value = fill_value_table(packed + at, first, last, buffers.values);
  if (first <= last) at += size_t(last - first + 1);
  if (at + 4 > c.size) return fail(why, "the Huffman block's length is cut short");
  p.huffman_bytes = uint32_t(packed[at]) | uint32_t(packed[at + 1]) << 8 |
                    uint32_t(packed[at + 2]) << 16 | uint32_t(packed[at + 3]) << 24;
  at += 4;
  if (p.huffman_bytes > c.size - at) return fail(why, "the Huffman block is cut short");
  p.huffman = packed + at;
  p.values = c.out_size / 2;
  buffers.planes.resize(p.values);
  p.planes = buffers.planes.data();
  return true;
}

// After the Huffman decoding: the wavelet undone on each plane, and the values through the
// table to the output.
bool finish(PizBuffers& buffers, const PizChunk& c, const Prepared& p, KernelIsa isa,
            const char** why) {
  const PizWaveletKernel wavelet = piz_wavelet_kernel(isa);
  uint16_t* plane = p.planes;
  for (int k = 0; k < c.channel_count; ++k) {
    const PizChannel& ch = c.channels[k];
    const int per = ch.bytes_per_sample / 2;
    for (int j = 0; j < per; ++j)
      wavelet(plane + j, ch.width, per, ch.height, per * ch.width, p.max_value);
    plane += size_t(ch.width) * size_t(ch.height) * size_t(per);
  }
  const ValueTable& table = buffers.values;
  if (!c.out) return place_channels(p.planes, c.channels, c.channel_count, c.lines, table, why);
  // Line by line, each channel's line of that line (a subsampled channel only on its lines).
  auto* o = reinterpret_cast<uint16_t*>(c.out);
  uint16_t* const end = o + p.values;
  std::vector<const uint16_t*>& channel_plane = buffers.channel_plane;
  channel_plane.resize(size_t(c.channel_count));
  plane = p.planes;
  for (int k = 0; k < c.channel_count; ++k) {
    const PizChannel& ch = c.channels[k];
    channel_plane[size_t(k)] = plane;
    plane += size_t(ch.width) * size_t(ch.height) * size_t(ch.bytes_per_sample / 2);
  }
  for (int y = 0; y < c.lines; ++y) {
    const int line = c.start_y + y;
    for (int k = 0; k < c.channel_count; ++k) {
      const PizChannel& ch = c.channels[k];
      const size_t run = size_t(ch.width) * size_t(ch.bytes_per_sample / 2);
      if (run == 0) continue;
      if (ch.y_sampling > 1 && line % ch.y_sampling != 0) continue;
      const int row = ch.y_sampling > 1 ? y / ch.y_sampling : y;
      if (row >= ch.height || run > size_t(end - o))
        return fail(why, "lines that do not match the channels' heights");
      const uint16_t* from = channel_plane[size_t(k)] + size_t(row) * run;
      for (size_t i = 0; i < run; ++i) o[i] = table.value[from[i]];
      o += run;
    }
  }
  if (o != end) return fail(why, "lines that do not fill the chunk");
  return true;
}

// A chunk's planes back to the allocator when they are larger than a thread keeps.
void release_large(PizBuffers& buffers) {
  if (buffers.planes.capacity() * sizeof(uint16_t) > kMaxKeptChunkBytes)
    std::vector<uint16_t>().swap(buffers.planes);
}

// A prepared chunk's Huffman block decoded alone, then finished.
bool decode_and_finish(PizBuffers& buffers, PizChunk& c, const Prepared& p, KernelIsa isa) {
  return decode_piz_huffman(p.huffman, p.huffman_bytes, p.planes, p.values, &c.why) &&
         finish(buffers, c, p, isa, &c.why);
}

HDRCAST_NOT_SPECIALISED void undo_with(PizBuffers& buffers, PizChunk& c, KernelIsa isa) {
  Prepared p;
  c.ok = prepare(buffers, c, p, &c.why) && decode_and_finish(buffers, c, p, isa);
  release_large(buffers);
}

HDRCAST_NOT_SPECIALISED void undo_two_with(PizBuffers& buffers_a, PizBuffers& buffers_b,
                                           PizChunk& a, PizChunk& b, KernelIsa isa) {
  Prepared pa, pb;
  const bool ready_a = prepare(buffers_a, a, pa, &a.why);
  const bool ready_b = prepare(buffers_b, b, pb, &b.why);
  if (ready_a && ready_b) {
    PizHuffmanBlock ha{pa.huffman, pa.huffman_bytes, pa.planes, pa.values};
    PizHuffmanBlock hb{pb.huffman, pb.huffman_bytes, pb.planes, pb.values};
    decode_two_piz_huffman(ha, hb);
    a.ok = ha.ok && finish(buffers_a, a, pa, isa, &a.why);
    b.ok = hb.ok && finish(buffers_b, b, pb, isa, &b.why);
    if (!ha.ok) a.why = ha.why;
    if (!hb.ok) b.why = hb.why;
  } else {
    a.ok = ready_a && decode_and_finish(buffers_a, a, pa, isa);
    b.ok = ready_b && decode_and_finish(buffers_b, b, pb, isa);
  }
  release_large(buffers_a);
  release_large(buffers_b);
}

// This thread's buffers: two sets, for undo_two_piz.
PizBuffers* thread_buffers() {
  thread_local PizBuffers buffers[2];
  return buffers;
}

}  // namespace

void undo_piz(PizChunk& c, KernelIsa isa) {
  undo_with(thread_buffers()[0], c, isa);
}

bool undo_piz(const uint8_t* packed, size_t size, const PizChannel* channels, int channel_count,
              int start_y, int lines, uint8_t* out, size_t out_size, KernelIsa isa,
              const char** why) {
  PizChunk c{packed, size, channels, channel_count, start_y, lines, out, out_size};
  undo_piz(c, isa);
  if (!c.ok) *why = c.why;
  return c.ok;
}

void undo_two_piz(PizChunk& a, PizChunk& b, KernelIsa isa) {
  PizBuffers* buffers = thread_buffers();
  undo_two_with(buffers[0], buffers[1], a, b, isa);
}

}  // namespace hdrcast
